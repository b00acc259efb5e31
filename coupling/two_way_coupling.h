#pragma once
// Stage 3b of the pipeline (docs/architecture.md): two-way coupling. The
// impact model's restitution e(v_k) at the nodes replaces the chamber's law
// for the sample (a table, linear between the nodes, e <= 1), the chamber
// runs once more with it, and its impacts V'_i are averaged with the same
// node profiles, <sigma>'(z) = sum_k W'_k sigma(z; v_k). A node is added if
// the new record reaches beyond the last one (by more than 2 %).
#include <vector>

#include "common/parameters.h"
#include "coupling/node_runner.h"
#include "coupling/pipeline.h"
#include "coupling/velocity_nodes.h"
#include "dynamics/chamber_parameters.h"

namespace usp::coupling
{
  struct TwoWayCoupling
  {
    bool done = false;
    std::vector<double> table_velocity, table_restitution; // m/s, 1
    std::vector<double> velocities;                        // m/s, the coupled chamber's sample impacts
    double mean_velocity = 0;                              // m/s
    std::vector<double> profile;                           // <sigma>'(z), Pa
    ProfileMetrics metrics;
  };

  /// Runs the coupled chamber into ctx.folder/chamber_coupled (may add a
  /// node to NODES).
  TwoWayCoupling couple_restitution(const dynamics::ChamberParameters &chamber,
                                    int replicas,
                                    const impact_fe::ImpactParameters &ip,
                                    VelocityNodes &nodes,
                                    NodeRunner &runner,
                                    usp::RunContext &ctx);

  /// The coupled average with the final nodes (after the nodes are final).
  void average_two_way(TwoWayCoupling &t, const VelocityNodes &nodes);
} // namespace usp::coupling
