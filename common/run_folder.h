#pragma once
// The one output folder every run writes (see docs/user_guide.md): the
// input as given, all parameters, a log, summary.json, HDF5 files, plots.
// Text files are written atomically (NAME.part, then rename). The log is a
// tee: what goes to the screen goes to log.txt, flushed per line.
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

namespace usp
{
  class RunFolder
  {
  public:
    /// Creates DIR (and parents); an existing folder is reused.
    /// quiet: only the log file, nothing on the screen.
    explicit RunFolder(const std::string &dir, bool quiet = false);

    const std::string &dir() const
    {
      return directory;
    }
    std::string path(const std::string &file) const
    {
      return directory + "/" + file;
    }

    /// Screen and log.txt. Each call writes one line (a newline is added).
    void log(const std::string &line);
    /// Only log.txt (detailed per-step lines).
    void log_file_only(const std::string &line);

    /// Writes DIR/NAME atomically.
    void write_text(const std::string &name, const std::string &content) const;

    bool quiet() const
    {
      return is_quiet;
    }
    double elapsed_seconds() const;

  private:
    std::string directory;
    bool is_quiet;
    std::ofstream log_stream;
    std::chrono::steady_clock::time_point start;
  };

  /// Writes PATH atomically (PATH.part + rename). Throws on failure.
  void write_file_atomic(const std::string &path, const std::string &content);
  /// Reads a whole file; throws InputError naming it if it cannot be read.
  std::string read_file(const std::string &path);
  bool file_exists(const std::string &path);

  /// Progress on the terminal (percentage, rate, ETA), at most every
  /// `interval` seconds, and a line in the log at each report.
  class Progress
  {
  public:
    Progress(RunFolder *folder,
             const std::string &what,
             double total,
             const std::string &unit,
             double interval_s = 2.0);
    void update(double done);
    void finish();

  private:
    RunFolder *folder;
    std::string what, unit;
    double total, interval;
    std::chrono::steady_clock::time_point start, last;
  };

  /// Provenance of the run (root attributes of every HDF5 file).
  struct Provenance
  {
    std::string version;      // project version + git revision
    std::string command_line; // as typed
    std::string date;         // ISO 8601, UTC
    std::string parameters;   // all parameters, JSON
    std::uint64_t seed = 0;
  };
  class H5Writer;
  void write_provenance(H5Writer &file, const Provenance &provenance);
  std::string iso_date_utc();
} // namespace usp
