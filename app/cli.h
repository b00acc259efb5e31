#pragma once
// The `usp` command line: options common to all subcommands, dispatch,
// the run folder's records, and the mapping of errors to exit codes
// (0 success, 1 internal error, 2 bad input, 3 solver failure).
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "common/parameters.h"

namespace usp::app
{
  /// Parses the command line and runs the subcommand. A subcommand's own
  /// restart check (Subcommand::check_restart) runs before anything is
  /// written in the restart folder.
  int run_command_line(int argc,
                       char **argv,
                       const std::vector<Subcommand> &subcommands);
  std::string version_text();
} // namespace usp::app
