#pragma once
// The impact model runs at velocity nodes, as the pipeline's stages ask for
// them (docs/architecture.md). Each run is stored in its own node file,
// nodes/node_v<V>_<hash>.h5, with named datasets in SI units and the
// fingerprint of its inputs (every impact parameter that changes the result,
// the velocity and the program version): a restart reuses a node file only
// if its fingerprint matches, else the node is recomputed. The runs are
// shared out over the MPI ranks; every rank gets every result.
#include <stdexcept>
#include <string>
#include <vector>

#include "common/run_folder.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/impact_parameters.h"

namespace usp::coupling
{
  /// Everything in P that changes an impact's result, as text.
  std::string impact_fingerprint(const impact_fe::ImpactParameters &p);

  /// A node file: the parts of an ImpactResult the pipeline uses.
  void write_node_file(const std::string &path, const std::string &fingerprint, const impact_fe::ImpactResult &r);
  /// Reads a node file written with FINGERPRINT; false if it is missing,
  /// truncated or was written with another fingerprint.
  bool read_node_file(const std::string &path, const std::string &fingerprint, impact_fe::ImpactResult &r);

  /// Thrown (on every rank) by NodeRunner::run when its wall time budget
  /// is spent: the finished node files are in place, the run stops cleanly.
  struct WallTimeBudgetSpent : std::runtime_error
  {
    using std::runtime_error::runtime_error;
  };

  class NodeRunner
  {
  public:
    /// Node files go to FOLDER/nodes (cleared on a fresh run); RESTART_DIR
    /// (empty: fresh run) is where earlier node files are looked for.
    /// WALL_TIME_BUDGET (s, 0: none): once FOLDER's elapsed time exceeds
    /// it, no further node is computed after the first one of this rank
    /// (run() throws WallTimeBudgetSpent).
    NodeRunner(RunFolder &folder,
               const std::string &version,
               const std::string &restart_dir,
               double wall_time_budget = 0);

    /// Runs (or reloads) the impacts with parameters P at the velocities,
    /// shared out over the ranks; every rank returns all results. LABEL
    /// names the purpose in the log. Collective.
    std::vector<impact_fe::ImpactResult>
    run(const std::vector<double> &velocities, const std::string &label, const impact_fe::ImpactParameters &p);

    /// Runs computed and reused, over all ranks (collective).
    int total_computed() const;
    int total_reused() const;

  private:
    RunFolder &folder;
    const std::string version, dir, restart_dir;
    const unsigned rank, ranks;
    const double wall_time_budget;
    int computed = 0, reused = 0;
  };
} // namespace usp::coupling
