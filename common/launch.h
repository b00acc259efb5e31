#pragma once
// Child processes (the plot scripts) launched with an argument vector
// (posix_spawn, no shell: quotes, spaces and $ in folder names are plain
// characters), waited for, their output into a log file.
#include <string>
#include <vector>

namespace usp
{
  class RunFolder;

  struct ProgramResult
  {
    int exit_code = 0;       // the child's exit code; 128 + N if killed by signal N; -1: not started
    std::string start_error; // why it could not be started (empty if it was)
    bool ok() const
    {
      return exit_code == 0;
    }
  };

  /// Runs ARGV[0] (an absolute path) with ARGV and waits for it. LOG_PATH
  /// non-empty: its stdout and stderr go there (truncated first); empty:
  /// inherited.
  ProgramResult run_program(const std::vector<std::string> &argv, const std::string &log_path = "");

  /// The plot script SCRIPT on FOLDER: /usr/bin/python3 SCRIPT DIR, output
  /// into DIR/LOG_NAME. On failure logs one warning naming the cause (no
  /// python3, the script missing, or the script's last error line, e.g.
  /// "ModuleNotFoundError: No module named 'matplotlib'") and the log.
  /// Returns true if the plots were drawn.
  bool run_plot_script(RunFolder &folder, const std::string &script, const std::string &log_name);

  /// The last non-empty line of the file (the error of a Python traceback).
  std::string last_line_of(const std::string &path);
} // namespace usp
