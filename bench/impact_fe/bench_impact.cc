// Speed against error of the impact model: mesh levels and time steps ->
// wall time beside the error of the peak residual stress, the compressive
// depth, the print diameter and the restitution against the finest run.
//
//   bench_impact                      the table (docs/performance.md)
//   bench_impact one [ENTRY=VALUE...] one impact with the given entries, all results printed
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "common/parameters.h"
#include "impact_fe/impact_model.h"
#include "impact_fe/impact_parameters.h"

using namespace usp::impact_fe;

namespace
{
  ImpactParameters make(const std::vector<std::string> &sets)
  {
    dealii::ParameterHandler prm;
    declare_impact_parameters(prm);
    for (const auto &s : sets)
      usp::set_parameter(prm, s);
    return parse_impact_parameters(prm);
  }

  void print(const ImpactResult &r)
  {
    const auto h = [](const char *k, double v) { std::printf("%-28s %.6g\n", k, v); };
    h("impact_velocity_m_s", r.impact_velocity_m_s);
    h("restitution", r.restitution);
    h("peak_force_N", r.peak_force_N);
    h("contact_time_s", r.contact_time_s);
    h("max_penetration_m", r.max_penetration_m);
    h("max_contact_radius_m", r.max_contact_radius_m);
    h("print_diameter_m", r.print_diameter_m);
    h("print_depth_m", r.print_depth_m);
    h("peak_residual_stress_Pa", r.peak_residual_stress_Pa);
    h("depth_of_peak_m", r.depth_of_peak_m);
    h("compressive_depth_m", r.compressive_depth_m);
    h("kinetic_energy_in_J", r.kinetic_energy_in_J);
    h("kinetic_energy_out_J", r.kinetic_energy_out_J);
    h("plastic_work_J", r.plastic_work_J);
    h("elastic_energy_J", r.elastic_energy_J);
    h("energy_balance_error",
      (r.kinetic_energy_in_J - r.kinetic_energy_out_J - r.plastic_work_J - r.elastic_energy_J) /
        r.kinetic_energy_in_J);
    h("max_von_mises_Pa", r.max_von_mises_Pa);
    h("max_peeq", r.max_peeq);
    h("estimated_contact_radius_m", r.estimated_contact_radius_m);
    h("time_steps", r.time_steps);
    h("newton_iterations", r.newton_iterations);
    h("step_cuts", r.step_cuts);
    h("dofs", r.dofs);
    h("wall_time_s", r.wall_time_s);
  }
} // namespace

int main(int argc, char **argv)
{
  try
    {
      std::vector<std::string> args(argv + 1, argv + argc);
      if (!args.empty() && args[0] == "one")
        {
          const ImpactParameters p = make(std::vector<std::string>(args.begin() + 1, args.end()));
          const ImpactResult r =
            simulate_impact(p, p.impact_velocity_m_s, [](const std::string &l) { std::cerr << l << '\n'; });
          print(r);
          return 0;
        }
      // Mesh levels (cells per estimated contact radius) at the default time
      // step against the finest mesh; time steps on the default mesh against
      // the smallest step; the grading outside the fine zone.
      struct Case
      {
        int cells, steps;
        double grading;
        int reference; // index of the reference case
      };
      // rows 1-5: mesh (reference row 5); rows 6-8: time step (reference row 8)
      std::vector<Case> cases = {{4, 25, 2.0, 4},
                                 {6, 25, 2.0, 4},
                                 {8, 25, 2.0, 4},
                                 {12, 25, 2.0, 4},
                                 {16, 25, 2.0, 4},
                                 {12, 12, 2.0, 7},
                                 {12, 25, 2.0, 7},
                                 {12, 50, 2.0, 7},
                                 {12, 25, 1.5, 4}};
      if (!args.empty() && args[0] == "quick")
        cases = {{4, 50, 1.5, 2}, {6, 50, 1.5, 2}, {8, 50, 1.5, 2}};
      std::vector<ImpactResult> rs;
      for (const auto &c : cases)
        {
          const ImpactParameters p = make({"Mesh/Cells per contact radius=" + std::to_string(c.cells),
                                           "Time stepping/Steps per contact time=" + std::to_string(c.steps),
                                           "Mesh/Grading ratio=" + std::to_string(c.grading)});
          rs.push_back(simulate_impact(p, p.impact_velocity_m_s));
          std::fprintf(stderr,
                       "cells %d steps %d grading %.2f: %.2f s\n",
                       c.cells,
                       c.steps,
                       c.grading,
                       rs.back().wall_time_s);
        }
      const auto err = [](double a, double b) { return 100 * std::abs(a - b) / std::abs(b); };
      std::printf("3 mm rigid 100Cr6 shot, 3 m/s, Al2024-T351 (Johnson-Cook); errors in %% against the "
                  "reference row\n");
      std::printf(
        "| cells/a | steps/t_c | grading | dofs | steps | Newton | wall s | peak sigma_rr MPa | err | "
        "compr. depth um | err | print diam um | err | restitution | err | ref |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
      for (std::size_t i = 0; i < rs.size(); ++i)
        {
          const ImpactResult &r = rs[i], &ref = rs[cases[i].reference];
          std::printf("| %d | %d | %.1f | %d | %d | %d | %.2f | %.2f | %.2f | %.1f | %.2f | %.1f | %.2f | "
                      "%.4f | %.2f | %d |\n",
                      cases[i].cells,
                      cases[i].steps,
                      cases[i].grading,
                      r.dofs,
                      r.time_steps,
                      r.newton_iterations,
                      r.wall_time_s,
                      r.peak_residual_stress_Pa / 1e6,
                      err(r.peak_residual_stress_Pa, ref.peak_residual_stress_Pa),
                      r.compressive_depth_m * 1e6,
                      err(r.compressive_depth_m, ref.compressive_depth_m),
                      r.print_diameter_m * 1e6,
                      err(r.print_diameter_m, ref.print_diameter_m),
                      r.restitution,
                      err(r.restitution, ref.restitution),
                      cases[i].reference + 1);
        }
      // Richardson extrapolation of the peak residual stress from the mesh
      // rows 8, 12, 16 cells/a: f = f_inf + c h^q solved for q by bisection.
      if (cases.size() > 4)
        {
          const double f1 = rs[2].peak_residual_stress_Pa, f2 = rs[3].peak_residual_stress_Pa,
                       f3 = rs[4].peak_residual_stress_Pa;
          // h = 1/8, 1/12, 1/16: solve f = f_inf + c h^q by bisection on q
          const double h1 = 1.0 / 8, h2 = 1.0 / 12, h3 = 1.0 / 16;
          double lo = 0.1, hi = 6;
          const auto g = [&](double q) {
            return (f1 - f2) / (std::pow(h1, q) - std::pow(h2, q)) -
                   (f2 - f3) / (std::pow(h2, q) - std::pow(h3, q));
          };
          if (g(lo) * g(hi) > 0)
            {
              std::printf(
                "\nRichardson (8, 12, 16 cells/a): no consistent order in (0.1, 6): the sequence %.2f, "
                "%.2f, %.2f MPa is not asymptotic\n",
                f1 / 1e6,
                f2 / 1e6,
                f3 / 1e6);
              return 0;
            }
          for (int it = 0; it < 100; ++it)
            {
              const double mid                = 0.5 * (lo + hi);
              (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
            }
          const double q    = 0.5 * (lo + hi);
          const double c    = (f2 - f3) / (std::pow(h2, q) - std::pow(h3, q));
          const double finf = f3 - c * std::pow(h3, q);
          std::printf(
            "\nRichardson (8, 12, 16 cells/a): observed order %.2f, extrapolated peak %.2f MPa; errors "
            "against it: 8 cells %.2f %%, 12 cells %.2f %%, 16 cells %.2f %%\n",
            q,
            finf / 1e6,
            err(f1, finf),
            err(f2, finf),
            err(f3, finf));
        }
      return 0;
    }
  catch (const std::exception &e)
    {
      std::cerr << "bench_impact: " << e.what() << '\n';
      return 1;
    }
}
