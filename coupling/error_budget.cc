// Stage 5 of the pipeline: the error budget (error_budget.h).
#include "coupling/error_budget.h"

#include <sstream>

namespace usp::coupling
{
  void ErrorBudget::add(const std::string &key, const std::string &label, double value)
  {
    parts.push_back({key, label, value});
  }

  double ErrorBudget::total() const
  {
    double e = 0;
    for (const auto &p : parts)
      e += std::isnan(p.value) ? 0.0 : p.value;
    return e;
  }

  double ErrorBudget::value(const std::string &key) const
  {
    for (const auto &p : parts)
      if (p.key == key)
        return p.value;
    return std::nan("");
  }

  std::string ErrorBudget::text() const
  {
    std::ostringstream s;
    s.precision(4);
    for (std::size_t i = 0; i < parts.size(); ++i)
      s << (i ? ", " : "") << parts[i].label << ' ' << parts[i].value;
    s << "; total " << total();
    return s.str();
  }
} // namespace usp::coupling
