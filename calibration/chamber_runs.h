#pragma once
// The chamber runs of a calibration: one replica = one seeded chamber run
// (dynamics::Simulation, no files), its true sample impacts after the
// warm-up and, for impact-set targets, the same chamber filmed by the
// virtual camera (measure/virtual_camera.h) and passed through the targets'
// estimator. Replicas are independent, so a batch runs on a pool of threads
// (one chamber per thread; nothing is shared but the read-only targets).
#include <cstdint>
#include <string>
#include <vector>

#include "calibration/targets.h"
#include "dynamics/chamber_parameters.h"

namespace usp::calibration
{
  struct ReplicaRun
  {
    bool ok = true;
    std::string failure; // why not ok
    ReplicaValues values;
    double wall_seconds  = 0;
    std::uint64_t events = 0;
    double simulated_to  = 0; // s: where the run stopped
  };

  /// P's seed is the replica's; the camera noise uses seed + 1000003 (as
  /// `usp measure`). A run stopped by P's budgets or stall guard
  /// ('Run/Wall time budget', 'Run/Event budget', 'Run/Stall limit') counts
  /// as failed, with the chamber's message.
  ReplicaRun run_replica(const dynamics::ChamberParameters &p, const std::vector<Target> &targets);

  /// All JOBS on up to THREADS threads (0: the hardware's); results in order.
  std::vector<ReplicaRun> run_batch(const std::vector<dynamics::ChamberParameters> &jobs,
                                    const std::vector<Target> &targets,
                                    unsigned threads);
} // namespace usp::calibration
