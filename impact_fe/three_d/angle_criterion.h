#pragma once
// When the axisymmetric model is enough for an oblique impact (issue 6,
// docs/theory_impact_3d.md section 4). The pipeline runs the axisymmetric
// model at the normal velocity V cos(theta); the 3D model measures how far
// the print-averaged residual stress profile (sigma_rr over the print disc,
// docs/theory_pipeline.md) of the oblique impact with friction is from it:
//     C(theta, V) = peak_3d(V, theta) / peak_axi(V cos theta)
// normalised by the same ratio at theta = 0 (which removes the bias of the
// two discretisations). The compressive depth stays within about 2 % up to
// 75 degrees; the peak does not. Measured with mu = 0.2, Al 2024-T351,
// 3 mm 100Cr6 shot, bench/impact_3d/bench_angle_criterion.cc.
#include <deal.II/base/mpi.h>

#include <vector>

#include "impact_fe/impact_parameters.h"
#include "impact_fe/three_d/impact_3d.h"

namespace usp::impact_fe::three_d
{
  /// The measured correction ratio C(theta, V) of the print-averaged peak
  /// residual stress (multiply the axisymmetric peak at V cos(theta) by it),
  /// linear in theta and in V between the measured nodes, V clamped to the
  /// measured range; theta in [0, 75] degrees (clamped).
  double averaged_peak_correction(double theta_deg, double speed_m_s);

  /// True where the axisymmetric model at V cos(theta) is off the 3D
  /// print-averaged peak by more than TOLERANCE (relative), i.e.
  /// |C(theta, V) - 1| > tolerance.
  bool three_d_needed(double theta_deg, double speed_m_s, double tolerance = 0.05);

  /// The smallest angle (degrees) at which three_d_needed() holds at speed
  /// V, searched in 0.5 degree steps; 90 if never.
  double threshold_angle_deg(double speed_m_s, double tolerance = 0.05);

  /// The print-averaged residual profiles of one 3D impact, on a given grid.
  struct ObliqueProfile
  {
    std::vector<double> depth_m;                   // the grid asked for
    std::vector<double> sigma_rr_print_average_Pa; // the pipeline's profile
    std::vector<double> sigma_xx_print_average_Pa; // along the sliding
    std::vector<double> sigma_yy_print_average_Pa; // across
    Impact3DResult result;                         // everything else
  };

  /// Runs one 3D impact at speed V, incidence THETA and friction MU with
  /// the axisymmetric model's entries BASE (shot, material, mesh, time
  /// stepping; the 3D defaults otherwise, no VTU) on COMM, and returns the
  /// print-averaged residual profiles interpolated (linearly) on DEPTH_M
  /// (depths >= 0 from the surface; the model's grid reaches max(DEPTH_M)).
  ObliqueProfile oblique_print_averaged_profile(const ImpactParameters &base,
                                                double speed_m_s,
                                                double theta_deg,
                                                double mu,
                                                const std::vector<double> &depth_m,
                                                MPI_Comm comm = MPI_COMM_SELF);
} // namespace usp::impact_fe::three_d
