#pragma once
// Errors the user can fix (bad parameter, missing file): the `usp` command
// prints the message alone and exits with code 2. Everything else is a bug
// or a failed computation (exit code 1).
#include <stdexcept>
#include <string>

namespace usp
{
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// A computation that did not converge or cannot go on (exit code 3).
  class SolverError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /// Throws InputError "entry 'NAME' = VALUE: must be WHAT" unless ok.
  void require(bool ok, const std::string &entry, double value, const std::string &what);
} // namespace usp
