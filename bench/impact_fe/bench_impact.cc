// Speed against error of the impact model: mesh levels and time steps ->
// wall time beside the error of the peak residual stress, the compressive
// depth, the print diameter and the restitution against the finest run.
//
//   bench_impact                      the table (docs/performance.md)
//   bench_impact one [ENTRY=VALUE...] one impact with the given entries, all results printed
//   bench_impact steps [ENTRY=VALUE...] fixed against adaptive time steps (default mesh)
//   bench_impact shot [ENTRY=VALUE...]  rigid against elastic shot on Al 2024, Ti-6Al-4V, Inconel 718
#include <cmath>
#include <cstdio>
#include <ctime>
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
    h("peak_centre_residual_stress_Pa", r.peak_centre_residual_stress_Pa);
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
    h("max_shot_von_mises_Pa", r.max_shot_von_mises_Pa);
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
      const std::vector<std::string> extra =
        args.size() > 1 ? std::vector<std::string>(args.begin() + 1, args.end()) : std::vector<std::string>{};
      const auto with = [&](std::vector<std::string> a) {
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
      };
      const auto cpu_run = [](const ImpactParameters &p, double v, double &cpu_s) {
        const std::clock_t start = std::clock();
        ImpactResult r           = simulate_impact(p, v);
        cpu_s                    = double(std::clock() - start) / CLOCKS_PER_SEC;
        return r;
      };
      if (!args.empty() && args[0] == "steps")
        {
          // Fixed against adaptive steps on the default mesh (extra entries
          // after "steps" apply to every run), errors against the finest
          // fixed step.
          struct StepCase
          {
            std::string label;
            std::vector<std::string> sets;
          };
          std::vector<StepCase> cs;
          for (int n : {12, 25, 50, 100, 200})
            cs.push_back({"fixed " + std::to_string(n), {"Time stepping/Steps per contact time=" + std::to_string(n)}});
          for (const auto &[ea, ef] : std::vector<std::pair<std::string, std::string>>{
                 {"2", "0.4"}, {"1", "0.2"}, {"1", "0.1"}, {"0.5", "0.2"}, {"0.5", "0.1"}, {"0.25", "0.05"}})
            cs.push_back({"adaptive " + ea + " cells, " + ef + " F",
                          {"Time stepping/Adaptive=true",
                           "Time stepping/Edge cells per step=" + ea,
                           "Time stepping/Force change per step=" + ef}});
          std::vector<ImpactResult> r(cs.size());
          std::vector<double> c(cs.size());
          for (std::size_t i = 0; i < cs.size(); ++i)
            {
              const ImpactParameters p = make(with(cs[i].sets));
              r[i]                     = cpu_run(p, p.impact_velocity_m_s, c[i]);
              std::fprintf(stderr, "%s: %.2f s cpu\n", cs[i].label.c_str(), c[i]);
            }
          const ImpactResult &f = r[4];
          const auto e = [](double a, double b) { return 100 * (a - b) / std::abs(b); };
          std::printf("| steps | time steps | Newton | cpu s | peak sigma_rr print avg MPa | err %% | compr. depth err %% "
                      "| print diam err %% | restitution | err %% |\n|---|---|---|---|---|---|---|---|---|---|\n");
          for (std::size_t i = 0; i < cs.size(); ++i)
            std::printf("| %s | %d | %d | %.2f | %.2f | %+.2f | %+.2f | %+.2f | %.4f | %+.2f |\n",
                        cs[i].label.c_str(),
                        r[i].time_steps,
                        r[i].newton_iterations,
                        c[i],
                        r[i].peak_residual_stress_Pa / 1e6,
                        e(r[i].peak_residual_stress_Pa, f.peak_residual_stress_Pa),
                        e(r[i].compressive_depth_m, f.compressive_depth_m),
                        e(r[i].print_diameter_m, f.print_diameter_m),
                        r[i].restitution,
                        e(r[i].restitution, f.restitution));
          return 0;
        }
      if (!args.empty() && args[0] == "shot")
        {
          // Rigid against elastic shot: three targets, the study's velocities.
          std::printf("| target | V m/s | shot | peak sigma_rr print avg MPa | compr. depth um | print diam um | "
                      "restitution | peak force N | steps | Newton | cpu s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
          for (const std::string m : {"Al2024-T351", "Ti6Al4V", "Inconel718"})
            for (double v : {2.0, 4.0, 6.0, 10.0})
              for (const std::string rigid : {"true", "false"})
                {
                  const ImpactParameters p = make(with({"Target material/Material=" + m, "Shot/Rigid=" + rigid}));
                  double c                 = 0;
                  const ImpactResult r     = cpu_run(p, v, c);
                  std::printf("| %s | %g | %s | %.1f | %.1f | %.1f | %.4f | %.1f | %d | %d | %.2f |\n",
                              m.c_str(),
                              v,
                              rigid == "true" ? "rigid" : "elastic",
                              r.peak_residual_stress_Pa / 1e6,
                              r.compressive_depth_m * 1e6,
                              r.print_diameter_m * 1e6,
                              r.restitution,
                              r.peak_force_N,
                              r.time_steps,
                              r.newton_iterations,
                              c);
                  std::fflush(stdout);
                }
          return 0;
        }
      // Mesh levels (cells per estimated contact radius) at the default time
      // step against the Richardson extrapolation of the three finest
      // meshes; time steps on the default mesh against the smallest step.
      struct Case
      {
        int cells, steps;
      };
      const int mesh_rows          = 6; // rows 1-6: mesh; the rest: time steps on 8 cells/a
      std::vector<Case> cases      = {{4, 25}, {6, 25}, {8, 25}, {12, 25}, {16, 25}, {24, 25},
                                      {8, 12}, {8, 50}, {8, 100}};
      if (!args.empty() && args[0] == "quick")
        cases = {{4, 25}, {6, 25}, {8, 25}};
      std::vector<ImpactResult> rs;
      std::vector<double> cpu;
      for (const auto &c : cases)
        {
          const ImpactParameters p   = make({"Mesh/Cells per contact radius=" + std::to_string(c.cells),
                                             "Time stepping/Steps per contact time=" + std::to_string(c.steps)});
          const std::clock_t start = std::clock();
          rs.push_back(simulate_impact(p, p.impact_velocity_m_s));
          cpu.push_back(double(std::clock() - start) / CLOCKS_PER_SEC);
          std::fprintf(stderr,
                       "cells %d steps %d: %.2f s wall, %.2f s cpu\n",
                       c.cells,
                       c.steps,
                       rs.back().wall_time_s,
                       cpu.back());
        }
      const auto err = [](double a, double b) { return 100 * std::abs(a - b) / std::abs(b); };
      // Richardson extrapolation from three meshes h1 > h2 > h3: f = f_inf + c h^q,
      // q by bisection; NaN when the three values admit no order in (0.1, 6).
      const auto richardson = [](double h1, double h2, double h3, double f1, double f2, double f3, double &q) {
        const auto g = [&](double x) {
          return (f1 - f2) / (std::pow(h1, x) - std::pow(h2, x)) - (f2 - f3) / (std::pow(h2, x) - std::pow(h3, x));
        };
        double lo = 0.1, hi = 6;
        if (g(lo) * g(hi) > 0)
          {
            q = std::nan("");
            return std::nan("");
          }
        for (int it = 0; it < 100; ++it)
          {
            const double mid                = 0.5 * (lo + hi);
            (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
          }
        q              = 0.5 * (lo + hi);
        const double c = (f2 - f3) / (std::pow(h2, q) - std::pow(h3, q));
        return f3 - c * std::pow(h3, q);
      };
      const bool full = int(rs.size()) > mesh_rows;
      const int n_mesh = full ? mesh_rows : int(rs.size());
      double ref_avg = rs[n_mesh - 1].peak_residual_stress_Pa, ref_ctr = rs[n_mesh - 1].peak_centre_residual_stress_Pa;
      std::string ref_note = "the finest mesh";
      if (n_mesh >= 3)
        {
          double q_avg = 0, q_ctr = 0;
          const ImpactResult &a = rs[n_mesh - 3], &b = rs[n_mesh - 2], &c = rs[n_mesh - 1];
          const double h1 = 1.0 / cases[n_mesh - 3].cells, h2 = 1.0 / cases[n_mesh - 2].cells,
                       h3 = 1.0 / cases[n_mesh - 1].cells;
          const double x_avg = richardson(h1, h2, h3, a.peak_residual_stress_Pa, b.peak_residual_stress_Pa,
                                          c.peak_residual_stress_Pa, q_avg);
          const double x_ctr = richardson(h1, h2, h3, a.peak_centre_residual_stress_Pa,
                                          b.peak_centre_residual_stress_Pa, c.peak_centre_residual_stress_Pa, q_ctr);
          std::printf("Richardson from %d, %d, %d cells/a: print average peak: order %.2f, extrapolated %.2f MPa; "
                      "axis peak: order %.2f, extrapolated %.2f MPa (nan: the three values admit no order in "
                      "(0.1, 6), not asymptotic; the finest mesh is then the reference)\n",
                      cases[n_mesh - 3].cells, cases[n_mesh - 2].cells, cases[n_mesh - 1].cells, q_avg,
                      x_avg / 1e6, q_ctr, x_ctr / 1e6);
          if (std::isfinite(x_avg))
            {
              ref_avg  = x_avg;
              ref_note = "the Richardson extrapolation (print average)";
            }
          if (std::isfinite(x_ctr))
            ref_ctr = x_ctr;
        }
      std::printf("\n3 mm rigid 100Cr6 shot, 3 m/s, Al2024-T351 (Johnson-Cook). Mesh rows: errors against %s "
                  "for the peaks, against the finest mesh for the rest; time-step rows: against the smallest "
                  "step. cpu = process CPU time (the machine is shared, wall time is not reliable).\n",
                  ref_note.c_str());
      std::printf("| cells/a | steps/t_c | dofs | steps | Newton | cpu s | wall s | peak sigma_rr print avg MPa | err %% | "
                  "peak on axis MPa | err %% | compr. depth um | err %% | print diam um | err %% | restitution | "
                  "err %% |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
      for (std::size_t i = 0; i < rs.size(); ++i)
        {
          const bool mesh_row    = int(i) < n_mesh;
          const ImpactResult &r  = rs[i];
          const ImpactResult &rf = mesh_row ? rs[n_mesh - 1] : rs.back();
          const double pa = mesh_row ? ref_avg : rf.peak_residual_stress_Pa;
          const double pc = mesh_row ? ref_ctr : rf.peak_centre_residual_stress_Pa;
          std::printf("| %d | %d | %d | %d | %d | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.1f | %.2f | %.1f | "
                      "%.2f | %.4f | %.2f |\n",
                      cases[i].cells,
                      cases[i].steps,
                      r.dofs,
                      r.time_steps,
                      r.newton_iterations,
                      cpu[i],
                      r.wall_time_s,
                      r.peak_residual_stress_Pa / 1e6,
                      err(r.peak_residual_stress_Pa, pa),
                      r.peak_centre_residual_stress_Pa / 1e6,
                      err(r.peak_centre_residual_stress_Pa, pc),
                      r.compressive_depth_m * 1e6,
                      err(r.compressive_depth_m, rf.compressive_depth_m),
                      r.print_diameter_m * 1e6,
                      err(r.print_diameter_m, rf.print_diameter_m),
                      r.restitution,
                      err(r.restitution, rf.restitution));
        }
      return 0;
    }
  catch (const std::exception &e)
    {
      std::cerr << "bench_impact: " << e.what() << '\n';
      return 1;
    }
}
