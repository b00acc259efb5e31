// Stage 3b of the pipeline: two-way coupling (two_way_coupling.h).
#include "coupling/two_way_coupling.h"

#include <algorithm>
#include <numeric>

#include "common/errors.h"
#include "coupling/impact_distribution.h"

namespace usp::coupling
{
  TwoWayCoupling couple_restitution(const dynamics::ChamberParameters &chamber,
                                    int replicas,
                                    const impact_fe::ImpactParameters &ip,
                                    VelocityNodes &nodes,
                                    NodeRunner &runner,
                                    usp::RunContext &ctx)
  {
    TwoWayCoupling t;
    t.done = true;
    for (std::size_t k = 0; k < nodes.velocity.size(); ++k)
      {
        t.table_velocity.push_back(nodes.velocity[k]);
        t.table_restitution.push_back(std::min(1.0, nodes.result[k].restitution));
      }
    dynamics::ChamberParameters coupled        = chamber;
    coupled.restitution[dynamics::top_surface] = dynamics::RestitutionLaw::table(t.table_velocity, t.table_restitution);
    ctx.folder.log("pipeline: two-way coupling, the chamber again with the sample's restitution from the "
                   "impact model");
    t.velocities = chamber_distribution(coupled, ctx, "chamber_coupled", replicas).record.normal_velocity;
    if (t.velocities.empty())
      throw SolverError("the chamber with the impact model's restitution recorded no sample impact");
    const double v_max_coupled = *std::max_element(t.velocities.begin(), t.velocities.end());
    if (v_max_coupled > nodes.velocity.back() * 1.02)
      nodes.insert({v_max_coupled}, runner.run({v_max_coupled}, "two-way coupling node", ip));
    return t;
  }

  void average_two_way(TwoWayCoupling &t, const VelocityNodes &nodes)
  {
    if (!t.done)
      return;
    std::vector<std::vector<double>> profiles;
    for (std::size_t k = 0; k < nodes.result.size(); ++k)
      profiles.push_back(nodes.profile(k));
    t.profile       = combine_profiles(node_weights(nodes.velocity, t.velocities), profiles);
    t.metrics       = profile_metrics(nodes.result.front().depth_m, t.profile);
    t.mean_velocity = std::accumulate(t.velocities.begin(), t.velocities.end(), 0.0) / t.velocities.size();
  }
} // namespace usp::coupling
