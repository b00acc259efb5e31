// The incidence-angle criterion (angle_criterion.h): the measured table and
// one 3D impact on a depth grid.
#include "impact_fe/three_d/angle_criterion.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "common/errors.h"

namespace usp::impact_fe::three_d
{
  namespace
  {
    // C(theta, V) - 1 measured by bench_angle_criterion (Q1, 3 cells per
    // contact radius, 20 steps per contact time, mu = 0.2, Al 2024-T351,
    // 3 mm 100Cr6, the stick as a constraint: 2026-12-14), normalised by
    // theta = 0 at the same V; docs/theory_impact_3d.md, section 4.
    constexpr std::array<double, 6> angles = {{0, 15, 30, 45, 60, 75}};
    struct Row
    {
      double speed;
      std::array<double, 6> correction;
    };
    const std::vector<Row> table = {
      {4.0, {{0.0, -0.0068, -0.0541, -0.0850, -0.0792, -0.0661}}},
      {10.0, {{0.0, +0.0077, -0.0326, -0.0732, -0.0965, -0.0895}}},
    };

    double row_value(const Row &r, double theta)
    {
      theta         = std::clamp(theta, angles.front(), angles.back());
      std::size_t k = 0;
      while (k + 2 < angles.size() && theta > angles[k + 1])
        ++k;
      const double s = (theta - angles[k]) / (angles[k + 1] - angles[k]);
      return (1 - s) * r.correction[k] + s * r.correction[k + 1];
    }
  } // namespace

  double averaged_peak_correction(double theta_deg, double speed_m_s)
  {
    if (speed_m_s <= table.front().speed)
      return 1 + row_value(table.front(), theta_deg);
    if (speed_m_s >= table.back().speed)
      return 1 + row_value(table.back(), theta_deg);
    std::size_t k = 0;
    while (k + 2 < table.size() && speed_m_s > table[k + 1].speed)
      ++k;
    const double s = (speed_m_s - table[k].speed) / (table[k + 1].speed - table[k].speed);
    return 1 + (1 - s) * row_value(table[k], theta_deg) + s * row_value(table[k + 1], theta_deg);
  }

  bool three_d_needed(double theta_deg, double speed_m_s, double tolerance)
  {
    return std::abs(averaged_peak_correction(theta_deg, speed_m_s) - 1) > tolerance;
  }

  double threshold_angle_deg(double speed_m_s, double tolerance)
  {
    for (double th = 0; th <= 75; th += 0.5)
      if (three_d_needed(th, speed_m_s, tolerance))
        return th;
    return 90;
  }

  ObliqueProfile oblique_print_averaged_profile(const ImpactParameters &base,
                                                double speed_m_s,
                                                double theta_deg,
                                                double mu,
                                                const std::vector<double> &depth_m,
                                                MPI_Comm comm)
  {
    require(!depth_m.empty(), "depth grid", 0.0, "at least one depth");
    Impact3DParameters p;
    p.base                 = base;
    p.base.velocities_m_s  = {};
    p.base.dynamic_target  = false;
    p.base.write_vtu       = false;
    p.impact_speed_m_s     = speed_m_s;
    p.incidence_angle_deg  = theta_deg;
    p.friction_coefficient = mu;
    p.write_vtu            = false;
    const double zmax      = *std::max_element(depth_m.begin(), depth_m.end());
    p.base.profile_depth_m = std::max(zmax, 1e-9);
    p.base.profile_points  = std::max(p.base.profile_points, 21);
    ObliqueProfile out;
    out.result             = simulate_impact_3d(p, comm);
    out.depth_m            = depth_m;
    const auto &z          = out.result.depth_m;
    const auto interpolate = [&](const std::vector<double> &s) {
      std::vector<double> v;
      for (double d : depth_m)
        {
          const auto it = std::upper_bound(z.begin(), z.end(), d);
          if (it == z.begin())
            v.push_back(s.front());
          else if (it == z.end())
            v.push_back(s.back());
          else
            {
              const std::size_t k = std::size_t(it - z.begin());
              const double w      = (d - z[k - 1]) / (z[k] - z[k - 1]);
              v.push_back((1 - w) * s[k - 1] + w * s[k]);
            }
        }
      return v;
    };
    out.sigma_rr_print_average_Pa = interpolate(out.result.sigma_rr_print_average_Pa);
    out.sigma_xx_print_average_Pa = interpolate(out.result.sigma_xx_print_average_Pa);
    out.sigma_yy_print_average_Pa = interpolate(out.result.sigma_yy_print_average_Pa);
    return out;
  }
} // namespace usp::impact_fe::three_d
