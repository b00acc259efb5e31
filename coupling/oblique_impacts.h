#pragma once
// Oblique impacts in the pipeline (docs/theory_pipeline.md, section
// "Oblique impacts"; the criterion is measured in docs/theory_impact_3d.md).
//
// The axisymmetric impact model sees only the normal velocity V_n of an
// impact at incidence angle theta. Where the criterion says the tangential
// part matters (theta > theta_c), the pipeline models the impact with the 3D
// model and writes its profile as
//
//     sigma(z; V_n, theta) = sigma_axi(z; V_n) + D(z; V_n, theta),
//     D(z; V_n, theta)     = sigma_3(z; V_n / cos theta, theta) - sigma_3(z; V_n, 0),
//
// D the 3D model's own change from the normal impact at the same normal
// velocity on the same 3D mesh, so that the 3D mesh's bias at normal
// incidence cancels and the converged axisymmetric profile is kept as the
// base. D is computed at the nodes of a tensor grid (V_n at quantiles of the
// impacts beyond theta_c) x (theta from theta_c to the largest angle, at most
// 80 deg), interpolated bilinearly (clamped outside the grid), and the
// averaged profile gains
//
//     <D>(z) = (1/N) sum_{i: theta_i > theta_c} D(z; V_n,i, theta_i).
//
// The impacts at theta <= theta_c stay axisymmetric; their error is
// estimated from D at the threshold, scaled as (theta/theta_c)^2 (D is even
// in theta: the sliding direction does not change the print-averaged
// in-plane stress), and enters the pipeline's error budget.
#include <deal.II/base/parameter_handler.h>

#include <functional>
#include <string>
#include <vector>

#include "common/parameters.h"
#include "coupling/sample_maps.h"
#include "impact_fe/impact_parameters.h"

namespace usp::coupling
{
  struct ObliqueParameters
  {
    bool three_d                 = false; // "Model = criterion"
    double threshold_angle_deg   = 13;
    double friction_coefficient  = 0.2;
    int velocity_nodes           = 2;
    int angle_nodes              = 2;
    int cells_per_contact_radius = 3;
    int finite_element_degree    = 1;
    int transition_layers        = 1;
  };

  /// Declares the subsection "Oblique impacts" at the current level.
  void declare_oblique_parameters(dealii::ParameterHandler &prm);
  /// Reads it (at the same level); throws InputError naming the entry.
  ObliqueParameters parse_oblique_parameters(dealii::ParameterHandler &prm);

  struct ObliqueCorrection
  {
    std::size_t impacts_axisymmetric = 0, impacts_three_d = 0;
    std::vector<double> velocity_nodes_m_s, angle_nodes_deg;
    /// D at the nodes, row iv * angle_nodes + it, on the profile depth grid.
    std::vector<std::vector<double>> node_change;
    /// The 3D normal-incidence reference profiles sigma_3(z; V_n, 0), per velocity node.
    std::vector<std::vector<double>> node_normal;
    /// <D>(z): to be added to the averaged profile.
    std::vector<double> averaged_change;
    /// Estimated error of the impacts left axisymmetric: relative to SCALE
    /// from D at the threshold (Model = criterion), or from the measured
    /// correction table of the averaged peak (Model = axisymmetric).
    double below_threshold_error = 0;
    /// sup_z |<D>| relative to SCALE.
    double change_relative     = 0;
    double threshold_angle_deg = 90; // impacts above it take the 3D change
    int runs_computed = 0, runs_reused = 0;
    double three_d_wall_s = 0;

    /// Adds WEIGHT x D(V_N, THETA) to PROFILE if THETA is above the
    /// threshold (bilinear on the grid, clamped outside it).
    void add_change(double v_n, double theta_deg, double weight, std::vector<double> &profile) const;
  };

  /// Computes the correction for RECORD (normal velocities and angles) on
  /// the depth grid of IP's profiles. PRINT_AVERAGE selects the profile
  /// (print average, or the axis as (sigma_xx + sigma_yy)/2). SCALE is the
  /// largest |sigma| of the axisymmetric nodes (for the relative errors).
  /// The 3D runs are shared out over the MPI ranks (one rank each) and
  /// stored in NODE_DIR (reused from RESTART_DIR if it holds one with the
  /// same KEY). Collective over MPI_COMM_WORLD; every rank gets the result.
  ObliqueCorrection compute_oblique_correction(const ObliqueParameters &op,
                                               const impact_fe::ImpactParameters &ip,
                                               const ImpactRecord &record,
                                               bool print_average,
                                               double scale,
                                               const std::string &key,
                                               const std::string &node_dir,
                                               const std::string &restart_dir,
                                               const std::function<void(const std::string &)> &log);

  /// The pipeline's oblique stage: compute_oblique_correction with the 3D
  /// node files in ctx.folder/nodes_3d (reused from the restart folder when
  /// their key matches) and one log line of the counts and the change.
  ObliqueCorrection oblique_stage(const ObliqueParameters &op,
                                  const impact_fe::ImpactParameters &ip,
                                  const ImpactRecord &record,
                                  bool print_average,
                                  double scale,
                                  usp::RunContext &ctx);
} // namespace usp::coupling
