#pragma once
// `usp chamber`: the parameter front end and the outputs of the chamber
// simulation (dynamics/). The physics and its defaults are described in
// docs/theory_chamber.md.
#include <deal.II/base/parameter_handler.h>

#include <vector>

#include "common/hdf5_file.h"
#include "common/parameters.h"
#include "dynamics/chamber_parameters.h"
#include "dynamics/simulation.h"
#include "dynamics/statistics.h"

namespace usp::coupling
{
  /// Declares subsections Chamber, Shot, Sonotrode, Restitution, Run,
  /// Coverage and Output at the current subsection level.
  void declare_chamber_parameters(dealii::ParameterHandler &prm);

  /// Reads what declare_chamber_parameters declared (at the same level) and
  /// checks the combinations; throws InputError naming the entry. The seed
  /// is not read here (it is the top-level "Random seed": set p.seed).
  dynamics::ChamberParameters parse_chamber_parameters(dealii::ParameterHandler &prm);

  struct ChamberStageResult
  {
    std::vector<dynamics::SampleImpact> impacts; // after the warm-up
    dynamics::ImpactStatistics statistics;
    dynamics::EventCounts counts;
    dynamics::SurfaceBalance balance;
    double wall_seconds             = 0;
    double events_per_second        = 0; // events (collisions + cell crossings) per wall second
    double impulse_balance          = 0; // time-averaged vertical impulse of all surfaces / weight
    double power_in_W               = 0; // from the sonotrode
    double power_dissipated_W       = 0; // in shot-shot, wall and sample contacts
    double energy_ledger_residual_J = 0; // round-off check of the bookkeeping
    double rotational_energy_share =
      0; // spin / total kinetic energy, mean over the flushes after the warm-up
    // A budget ('Run/Wall time budget', 'Run/Event budget') ends the run
    // early: stop_reason says which, and every figure above covers
    // [warm-up, simulated_end] only. A stall throws SolverError instead
    // (after writing the outputs).
    dynamics::StopReason stop_reason = dynamics::StopReason::none;
    std::string stop_message;
    double simulated_end = 0; // s
  };

  /// Runs the chamber and writes ctx.folder/impacts.h5, summary.json and
  /// the plots (if p.make_plots). The seed is ctx.seed. Budgets:
  /// p.wall_time_budget, p.event_budget (result.stop_reason); a stall
  /// (p.stall_events_per_ms_per_shot) throws SolverError after writing.
  ChamberStageResult run_chamber_stage(const dynamics::ChamberParameters &p, usp::RunContext &ctx);

  /// Everything that makes the chamber's trajectories, one "name = value"
  /// line per entry (exact values, the version and the seed included): the
  /// provenance of a checkpoint, compared on --restart.
  std::string chamber_fingerprint(const dynamics::ChamberParameters &p);
  /// Checks that DIR holds a checkpoint (checksum) made with P's fingerprint
  /// and before P's End time; throws InputError naming every differing
  /// entry otherwise (nothing is written). Returns the checkpoint's time, s.
  /// The pipeline can call it for its chamber/ folder.
  double check_chamber_restart(const dynamics::ChamberParameters &p, const std::string &dir);

  /// check_chamber_restart on the parsed entries of `usp chamber` (the
  /// command line runs it before anything is written in DIR).
  void chamber_restart_check(dealii::ParameterHandler &prm, const std::string &dir);

  /// Writes one histogram (NAME/lower_edge in UNIT, NAME/percent) of WHAT.
  void write_histogram(usp::H5Writer &h5,
                       const std::string &name,
                       const dynamics::Histogram &hist,
                       const std::string &unit,
                       const std::string &what);
  /// Writes the study's histograms and the coverage map of ST in the
  /// layout of impacts.h5 (histograms/..., coverage/...).
  void write_impact_statistics(usp::H5Writer &h5, const dynamics::ImpactStatistics &st);

  usp::Subcommand chamber_subcommand();
} // namespace usp::coupling
