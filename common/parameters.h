#pragma once
// Parameter files in deal.II's ParameterHandler format (.prm or .json):
// each stage declares its entries once (default, Pattern, doc string with the
// unit) and reads them into a plain struct. These helpers turn deal.II's
// exceptions into one-line InputErrors that name the file and the entry.
#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/run_folder.h"

namespace usp
{
  /// Parses TEXT (prm, or JSON if it starts with '{') into PRM; SOURCE names
  /// it in error messages (a file name, "the default scene", ...).
  void parse_parameters(dealii::ParameterHandler &prm, const std::string &text, const std::string &source);

  /// "Section/Subsection/Entry=value": sets one entry; throws InputError
  /// naming the entry and its allowed values if it does not exist or the
  /// value does not match the pattern.
  void set_parameter(dealii::ParameterHandler &prm, const std::string &assignment);

  /// All parameters, defaults resolved (prm text / JSON text).
  std::string parameters_as_prm(const dealii::ParameterHandler &prm);
  std::string parameters_as_json(const dealii::ParameterHandler &prm);
  /// Defaults with their documentation.
  std::string parameters_documented(const dealii::ParameterHandler &prm, bool json);

  /// Splits a comma-separated list of doubles ("1, 2.5, 3"); throws InputError
  /// naming ENTRY on a bad number.
  std::vector<double> parse_double_list(const std::string &text, const std::string &entry);

  /// One `usp` subcommand. The framework (app/) handles the options common
  /// to all of them: FILE, --set, --seed, -o, --validate, --print-parameters,
  /// --test-output, --restart; writes original.prm, parameters.prm/.json.
  /// Enters a subsection of PRM and leaves it on every exit (a throwing
  /// parse does not leave the handler inside it).
  struct ParameterSection
  {
    dealii::ParameterHandler &prm;
    ParameterSection(dealii::ParameterHandler &p, const std::string &name)
        : prm(p)
    {
      prm.enter_subsection(name);
    }
    ~ParameterSection()
    {
      prm.leave_subsection();
    }
    ParameterSection(const ParameterSection &) = delete;
    ParameterSection &operator=(const ParameterSection &) = delete;
  };

  struct RunContext
  {
    RunContext(RunFolder &folder, dealii::ParameterHandler &prm)
        : folder(folder)
        , prm(prm)
    {}
    RunFolder &folder;
    dealii::ParameterHandler &prm; // parsed and checked
    std::uint64_t seed = 0;        // "Random seed", after --seed
    Provenance provenance;
    bool test_output = false; // print the short fixed-precision summary on stdout
    std::string restart_dir;  // --restart DIR (empty: fresh run)
    std::string input_file;   // empty: the default scene (inputs/, Subcommand::default_scene)
  };

  struct Subcommand
  {
    std::string name;
    std::string summary;        // one line for `usp --help`
    std::string description;    // a paragraph for `usp NAME --help`
    std::string default_scene;  // the scene run when no FILE is given: a file of inputs/, relative to it
    std::string default_output; // default output folder name
    /// Declares every entry (must include a top-level "Random seed").
    std::function<void(dealii::ParameterHandler &)> declare;
    /// Reads the parsed entries and checks combinations; throws InputError.
    std::function<void(dealii::ParameterHandler &)> check;
    /// Runs; returns the exit code.
    std::function<int(RunContext &)> run;
    /// The subcommand can continue a run (`--restart DIR`); without it the
    /// framework refuses --restart before anything is read or written.
    bool restartable = false;
    /// Optional: checks, before anything is written, that the parsed
    /// parameters may continue the run in RESTART_DIR (throws InputError
    /// naming what differs). The framework has already checked that the
    /// folder exists and holds a run of this subcommand (run.json).
    std::function<void(const dealii::ParameterHandler &, const std::string &restart_dir)> check_restart;
  };
} // namespace usp
