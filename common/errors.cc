#include "common/errors.h"

#include <sstream>

namespace usp
{
  void require(bool ok, const std::string &entry, double value, const std::string &what)
  {
    if (ok)
      return;
    std::ostringstream s;
    s.precision(12);
    s << "entry '" << entry << "' = " << value << ": must be " << what;
    throw InputError(s.str());
  }
} // namespace usp
