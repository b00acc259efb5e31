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
  /// Checks `usp SUB --restart DIR` for SUB before anything is written in
  /// DIR (after the parameters are parsed and checked); throws InputError
  /// to refuse.
  using RestartCheck = std::function<void(dealii::ParameterHandler &, const std::string &dir)>;

  int run_command_line(int argc,
                       char **argv,
                       const std::vector<Subcommand> &subcommands,
                       const std::map<std::string, RestartCheck> &restart_checks = {});
  std::string version_text();
} // namespace usp::app
