// The incidence-angle criterion of issue 6 ("when 3D is needed"): for each
// incidence angle theta and speed V, one 3D impact (friction coefficient
// mu) against the axisymmetric model at the normal velocity V cos(theta),
// on the print-averaged residual stress profile that the pipeline uses
// (docs/theory_pipeline.md): peak of sigma_rr, its depth, the compressive
// depth; plus the 3D print's asymmetry (peak of the averaged sigma_xx, along
// the sliding, against sigma_yy, across). The ratio to the same quantities at
// theta = 0 (the normal 3D impact at V against the axisymmetric one) is
// also printed: it removes the bias of the two discretisations, which the
// normal test measures (docs/theory_impact_3d.md). Prints figures, asserts
// nothing:
//   bench_angle_criterion [--angles 0,15,...] [--velocities 2,4,...] [--out FILE] [Entry=value ...]
// The entries apply to the 3D model (and so to the axisymmetric run, which
// shares the mesh and time-stepping entries); defaults: the tests' coarse
// mesh at 4 cells per contact radius, mu = 0.2.
#include <deal.II/base/mpi.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/parameters.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/three_d/impact_3d.h"

using namespace usp::impact_fe;
using namespace usp::impact_fe::three_d;

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const bool root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
  std::vector<std::string> sets = {"Output/Write VTU=false",        "Output/Plots=false",
                                   "Mesh/Finite element degree=1",  "Mesh/Target size=20",
                                   "Mesh/Fine zone radius=1.2",     "Mesh/Fine zone depth=2",
                                   "Three-d/Transition layers=1",   "Output/Profile points=41",
                                   "Mesh/Cells per contact radius=4", "Three-d/Friction coefficient=0.2"};
  std::vector<double> angles = {0, 15, 30, 45, 60, 75}, speeds = {2, 4, 6, 10};
  std::string out_file;
  for (int i = 1; i < argc; ++i)
    {
      if (!std::strcmp(argv[i], "--angles") && i + 1 < argc)
        angles = usp::parse_double_list(argv[++i], "--angles");
      else if (!std::strcmp(argv[i], "--velocities") && i + 1 < argc)
        speeds = usp::parse_double_list(argv[++i], "--velocities");
      else if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
        out_file = argv[++i];
      else
        sets.emplace_back(argv[i]);
    }
  FILE *out = nullptr;
  if (root && !out_file.empty())
    out = std::fopen(out_file.c_str(), "w");
  const char *header =
    "# theta_deg V_m_s Vn_m_s mu dofs wall_3d_s | 3D averaged sigma_rr: peak_Pa depth_of_peak_m compressive_depth_m"
    " | axisymmetric at Vn: peak_Pa depth_of_peak_m compressive_depth_m | err_peak err_depth_peak err_compressive_depth"
    " | 3D: avg_peak_sxx_Pa avg_peak_syy_Pa asym_xx_yy | print_radius_3d_m print_radius_axi_m | axis peak 3D sxx_Pa axi_Pa"
    " | restitution 3D axi | vt_out_m_s spin_out_rad_s | err_peak/err_peak(theta=0) (ratio of ratios)\n";
  if (root)
    {
      std::printf("%s", header);
      if (out)
        std::fprintf(out, "%s", header);
    }
  try
    {
      for (double V : speeds)
        {
          double ratio0 = 1, ratio0_depth = 1;
          for (double theta : angles)
            {
              // The profile depth: 4 estimated contact radii at the normal velocity.
              dealii::ParameterHandler prm;
              declare_impact_3d_parameters(prm);
              for (const auto &s : sets)
                usp::set_parameter(prm, s);
              usp::set_parameter(prm, "Impact velocity=" + std::to_string(V));
              usp::set_parameter(prm, "Three-d/Incidence angle=" + std::to_string(theta));
              Impact3DParameters p = parse_impact_3d_parameters(prm);
              const double a_n     = estimated_contact_radius(p.base, p.normal_velocity());
              p.base.profile_depth_m = 5 * a_n;
              const Impact3DResult r = simulate_impact_3d(p, MPI_COMM_WORLD, [&](const std::string &l) {
                if (root && l.find("warning") != std::string::npos)
                  std::printf("# theta %g V %g:%s\n", theta, V, l.c_str());
              });
              ImpactParameters pa    = p.base;
              pa.target_size         = r.target_half_width_m / r.estimated_contact_radius_m;
              const ImpactResult ra  = simulate_impact(pa, p.normal_velocity());
              const double ep        = r.average_peak_residual_stress_Pa / ra.peak_residual_stress_Pa;
              const double edp       = r.average_depth_of_peak_m / ra.depth_of_peak_m;
              const double ecd       = r.average_compressive_depth_m / ra.compressive_depth_m;
              if (theta == 0)
                {
                  ratio0       = ep;
                  ratio0_depth = ecd;
                }
              if (root)
                {
                  char line[2048];
                  std::snprintf(line,
                                sizeof(line),
                                "%4.0f %5.2f %7.4f %.2f %lld %6.1f | %.5g %.4g %.4g | %.5g %.4g %.4g | %+.4f %+.4f %+.4f"
                                " | %.5g %.5g %+.4f | %.4g %.4g | %.5g %.5g | %.4f %.4f | %.4g %.4g | %+.4f %+.4f\n",
                                theta, V, p.normal_velocity(), p.friction_coefficient, r.dofs, r.wall_time_s,
                                r.average_peak_residual_stress_Pa, r.average_depth_of_peak_m,
                                r.average_compressive_depth_m, ra.peak_residual_stress_Pa, ra.depth_of_peak_m,
                                ra.compressive_depth_m, ep - 1, edp - 1, ecd - 1, r.average_peak_sigma_xx_Pa,
                                r.average_peak_sigma_yy_Pa,
                                r.average_peak_sigma_xx_Pa / r.average_peak_sigma_yy_Pa - 1, r.print_radius_m,
                                0.5 * ra.print_diameter_m, r.peak_residual_stress_Pa,
                                ra.peak_centre_residual_stress_Pa, r.restitution_normal, ra.restitution,
                                r.tangential_velocity_out_m_s, r.spin_out_rad_s, ep / ratio0 - 1,
                                ecd / ratio0_depth - 1);
                  std::printf("%s", line);
                  std::fflush(stdout);
                  if (out)
                    {
                      std::fprintf(out, "%s", line);
                      std::fflush(out);
                    }
                }
            }
        }
    }
  catch (const std::exception &e)
    {
      if (root)
        std::fprintf(stderr, "bench_angle_criterion: %s\n", e.what());
      return 1;
    }
  if (out)
    std::fclose(out);
  return 0;
}
