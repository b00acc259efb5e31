#pragma once
// The chamber-to-stress pipeline (docs/theory_pipeline.md).
//
// The chamber gives N sample impacts with normal velocities V_i. The
// residual stress profile of one impact, sigma(z; V), comes from the impact
// model. What the peened part sees is, to first order, the average over the
// impacts
//
//     <sigma>(z) = (1/N) sum_i sigma(z; V_i),
//
// which differs from the nominal sigma(z; <V>) because sigma is not linear
// in V. The impact model is run only at a few velocity nodes v_0 < ... < v_K
// and sigma(z; V) is interpolated linearly in V between them, so
//
//     <sigma>(z) = sum_k W_k sigma(z; v_k),
//
// with weights W_k = (1/N) sum_i lambda_k(V_i) (the hat functions of the
// nodes); pipeline.h5 stores W_k and every node profile, so the average can
// be recomputed by anyone. Below Johnson's yield onset velocity V_y an impact
// is elastic and leaves no residual stress: v = V_y is a node with a zero
// profile. Nodes start at quantiles of the impact distribution and are
// added by bisection where the profile computed at an interval's midpoint
// differs from the interpolation of its end nodes by more than the tolerance
// (relative to the largest |sigma| of all nodes).
#include <string>
#include <vector>

#include "common/parameters.h"

namespace usp::coupling
{
  /// Scalar measures of a residual stress depth profile sigma(z) (Pa) on an
  /// increasing depth grid z (m, 0 = surface). A profile whose most
  /// compressive value is above -ROUND_OFF_PA (e.g. 1e-6 of the yield stress:
  /// the round-off of a purely elastic impact) has no compressive layer:
  /// every measure is 0. A compressive layer that does not end above the
  /// grid's last depth reports that depth with compressive_depth_at_grid_end
  /// set: the true depth is larger (a deeper Impact/Output/Profile depth).
  struct ProfileMetrics
  {
    double peak_stress_Pa           = 0; // most compressive value (negative), 0 if none
    double depth_of_peak_m          = 0;
    double compressive_depth_m      = 0; // first zero crossing below the peak (grid end if none)
    double compressive_integral_N_m = 0; // integral of min(sigma, 0) dz, Pa m
    bool compressive_depth_at_grid_end = false; // no zero crossing: a lower bound
  };
  ProfileMetrics profile_metrics(const std::vector<double> &z, const std::vector<double> &sigma, double round_off_Pa = 0);

  /// The round-off stress of the impact model for yield stress Y (Pa): 1e-6 Y.
  inline double round_off_stress(double yield_stress_Pa)
  {
    return 1e-6 * yield_stress_Pa;
  }

  /// Interpolation weights of the hat functions of the (increasing) nodes at
  /// velocity v: returns (k, lambda) with sigma(v) = (1-lambda) s_k + lambda s_{k+1};
  /// v beyond the last node is clamped to it.
  std::pair<std::size_t, double> locate(const std::vector<double> &nodes, double v);

  /// Node weights W_k of the average over the velocities (sum W_k = 1).
  std::vector<double> node_weights(const std::vector<double> &nodes, const std::vector<double> &velocities);

  /// sum_k W_k profiles[k]: the average of the node profiles with weights W.
  std::vector<double> combine_profiles(const std::vector<double> &w,
                                       const std::vector<std::vector<double>> &profiles);

  usp::Subcommand pipeline_subcommand();
} // namespace usp::coupling
