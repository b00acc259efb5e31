#pragma once
// Stage 2 of the pipeline (docs/architecture.md): the adaptive set of
// velocity nodes v_0 < ... < v_K where the impact model is run, with the
// interpolation error of the averaged profile.
//
// sigma(z; V) is interpolated linearly between the nodes. Below Johnson's
// yield onset velocity V_y an impact is elastic: v = V_y is a node with a
// zero profile. The nodes start at quantiles of the impacts; an interval
// [a, b] holding the share p of the impacts carries the error
//
//     e = sup_z |sigma(z; m) - (sigma(z; a) + sigma(z; b))/2| / S,   m = (a+b)/2,
//
// S the largest |sigma| of all nodes (1 while unchecked; e/4 predicted for
// the halves of a checked interval, linear interpolation converging as h^2).
// Criterion "averaged profile": bisect (Doerfler marking) until
// E = sum_intervals p e <= Tolerance; "every profile": bisect every interval
// holding impacts until its own e <= Tolerance.
#include <string>
#include <vector>

#include "coupling/impact_distribution.h"
#include "coupling/node_runner.h"

namespace usp::coupling
{
  struct NodeRefinement
  {
    double tolerance        = 0.03;
    int initial_nodes       = 5;
    int maximum_nodes       = 24;
    bool averaged_criterion = true; // "averaged profile", else "every profile"
    bool print_average      = true; // which profile is refined (Pipeline/Stress profile)
  };

  struct VelocityNodes
  {
    std::vector<double> velocity;              // m/s, increasing
    std::vector<impact_fe::ImpactResult> result; // per node
    double yield_velocity        = 0;            // m/s, the elastic node (if below the others)
    double interpolation_error   = 0;            // E, relative to S
    double interpolation_bound   = 0;            // E without the h^2 prediction
    bool interpolation_tolerance_met = true;     // E <= Tolerance (or every e, criterion every profile)
    int runs                     = 0;            // impact model runs at the nodes
    bool print_average           = true;

    /// The profile that is averaged at node K (Pa).
    const std::vector<double> &profile(std::size_t k) const;
    /// S: the largest |sigma| of the node profiles (1 if all are 0), Pa.
    double scale() const;
    /// Inserts nodes keeping the velocities increasing.
    void insert(const std::vector<double> &v, const std::vector<impact_fe::ImpactResult> &r);
    /// The velocities of the nodes that are impact model runs (not the elastic node).
    std::vector<double> computed_velocities() const;
  };

  /// The elastic node at V_Y: a copy of TEMPLATE_RESULT with zero profiles.
  impact_fe::ImpactResult elastic_node(const impact_fe::ImpactResult &template_result, double v_yield);

  /// The initial nodes at quantiles of the impacts (impact_distribution.h).
  std::vector<double> initial_node_velocities(const ImpactDistribution &d, double v_yield, int count);

  /// Places and refines the nodes for D with impact parameters IP.
  VelocityNodes compute_velocity_nodes(const ImpactDistribution &d,
                                       const impact_fe::ImpactParameters &ip,
                                       const NodeRefinement &refinement,
                                       NodeRunner &runner,
                                       RunFolder &folder);
} // namespace usp::coupling
