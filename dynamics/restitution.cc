#include "dynamics/restitution.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace usp::dynamics
{
  RestitutionLaw::RestitutionLaw(double c0, double v0)
      : c_0(c0)
      , v_0(v0)
  {
    if (!(c0 > 0.0 && c0 <= 1.0) || !(v0 > 0.0))
      throw std::invalid_argument("restitution: need 0 < C0 <= 1 and V0 > 0");
  }

  RestitutionLaw RestitutionLaw::table(const std::vector<double> &speeds, const std::vector<double> &values)
  {
    if (speeds.empty() || speeds.size() != values.size())
      throw std::invalid_argument("restitution table: as many speeds as values, at least one");
    for (std::size_t k = 0; k < speeds.size(); ++k)
      {
        if (k > 0 && !(speeds[k] > speeds[k - 1]))
          throw std::invalid_argument("restitution table: speeds must increase strictly");
        if (!(values[k] > 0.0 && values[k] <= 1.0))
          throw std::invalid_argument("restitution table: values must lie in (0, 1]");
      }
    RestitutionLaw law;
    law.table_v = speeds;
    law.table_c = values;
    law.c_0     = values.front();
    law.v_0     = speeds.front();
    return law;
  }

  double RestitutionLaw::operator()(double v) const
  {
    if (!table_v.empty())
      {
        if (v <= table_v.front())
          return table_c.front();
        if (v >= table_v.back())
          return table_c.back();
        const auto k =
          static_cast<std::size_t>(std::upper_bound(table_v.begin(), table_v.end(), v) - table_v.begin());
        const double s = (v - table_v[k - 1]) / (table_v[k] - table_v[k - 1]);
        return table_c[k - 1] + s * (table_c[k] - table_c[k - 1]);
      }
    if (v < v_0)
      return c_0;
    return c_0 * std::pow(v / v_0, -0.25);
  }
} // namespace usp::dynamics
