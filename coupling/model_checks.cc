// Stage 3 of the pipeline: the model checks (model_checks.h).
#include "coupling/model_checks.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "coupling/pipeline.h"

namespace usp::coupling
{
  using impact_fe::ImpactParameters;
  using impact_fe::ImpactResult;

  namespace
  {
    /// c = |peak_cheap - peak_costly| / |peak_costly| (0 if the latter is 0).
    double relative_change(const ImpactResult &cheap, const ImpactResult &costly)
    {
      return costly.peak_residual_stress_Pa != 0
               ? std::abs(cheap.peak_residual_stress_Pa - costly.peak_residual_stress_Pa) /
                   std::abs(costly.peak_residual_stress_Pa)
               : 0.0;
    }

    /// Every computed node of NODES again with IP (the elastic nodes stay).
    void recompute_nodes(VelocityNodes &nodes, const std::string &label, const ImpactParameters &ip, NodeRunner &runner)
    {
      const std::vector<double> computed = nodes.computed_velocities();
      const auto redone                  = runner.run(computed, label, ip);
      for (std::size_t k = 0, j = 0; k < nodes.velocity.size(); ++k)
        if (j < computed.size() && nodes.velocity[k] == computed[j])
          nodes.result[k] = redone[j++];
    }
  } // namespace

  ModelCheck
  choose_resolution(ImpactParameters &ip, double v_mean, double tolerance, NodeRunner &runner, RunFolder &folder)
  {
    ModelCheck check;
    const std::vector<int> ladder = {3, 4, 6, 8, 12, 16, 24, 32};
    auto peak_at                  = [&](int cells) {
      ImpactParameters q         = ip;
      q.cells_per_contact_radius = cells;
      ++check.runs;
      return runner.run({v_mean}, "resolution " + std::to_string(cells) + " cells per contact radius", q)
        .front()
        .peak_residual_stress_Pa;
    };
    std::size_t i = 0;
    double coarse = peak_at(ladder[0]);
    for (; i + 1 < ladder.size(); ++i)
      {
        const double fine = peak_at(ladder[i + 1]);
        check.error       = fine != 0 ? std::abs(coarse - fine) / std::abs(fine) : 0.0;
        if (check.error <= tolerance / 3)
          break;
        coarse = fine;
      }
    if (i + 1 == ladder.size())
      {
        i            = ladder.size() - 1; // the finest rung, error from the last pair
        check.choice = "finest rung of the ladder (tolerance/3 not reached)";
      }
    else
      check.choice = "from the tolerance (cells per contact radius " + std::to_string(ladder[i]) + " against " +
                     std::to_string(ladder[i + 1]) + ")";
    ip.cells_per_contact_radius = ladder[i];
    char text[200];
    std::snprintf(text,
                  sizeof(text),
                  "pipeline: impact mesh with %d cells per contact radius, discretisation error %.2f %% "
                  "(target %.2f %%)",
                  ip.cells_per_contact_radius,
                  100 * check.error,
                  100 * tolerance / 3);
    folder.log(text);
    return check;
  }

  ModelCheck check_target_inertia(ImpactParameters &ip,
                                  VelocityNodes &nodes,
                                  double tolerance,
                                  bool enabled,
                                  NodeRunner &runner,
                                  RunFolder &folder)
  {
    ModelCheck check;
    check.choice = ip.dynamic_target ? "dynamic (set in Impact/Time stepping)" : "quasi-static";
    if (!enabled || ip.dynamic_target)
      return check;
    if (!ip.rigid)
      {
        check.choice = "quasi-static (not checked: the dynamic target needs the rigid shot)";
        return check;
      }
    ImpactParameters dynamic  = ip;
    dynamic.dynamic_target    = true;
    const ImpactResult &quasi = nodes.result.back();
    const ImpactResult other  = runner.run({nodes.velocity.back()}, "inertia check (dynamic target)", dynamic).front();
    check.runs                = 1;
    check.error               = relative_change(quasi, other);
    check.change              = check.error;
    const double restitution_change = std::abs(quasi.restitution - other.restitution);
    const bool keep                 = check.error <= tolerance / 3;
    char line[300];
    std::snprintf(line,
                  sizeof(line),
                  "pipeline: target inertia at V = %.4f m/s changes the peak by %.2f %% and the restitution "
                  "by %.4f: %s",
                  nodes.velocity.back(),
                  100 * check.error,
                  restitution_change,
                  keep ? "the quasi-static target is kept (within Tolerance/3)"
                       : "beyond Tolerance/3, every node is recomputed with the dynamic target");
    folder.log(line);
    if (keep)
      {
        check.choice = "quasi-static (dynamic check at the fastest node within Tolerance/3)";
        return check;
      }
    ip.dynamic_target                 = true;
    check.switched                    = true;
    check.choice                      = "dynamic (the quasi-static target missed Tolerance/3 at the fastest node)";
    recompute_nodes(nodes, "dynamic target", ip, runner);
    check.error = 0; // the nodes are now dynamic
    return check;
  }

  ModelCheck check_shot_model(ImpactParameters &ip,
                              VelocityNodes &nodes,
                              const std::vector<double> &velocities,
                              double tolerance,
                              bool enabled,
                              NodeRunner &runner,
                              RunFolder &folder)
  {
    ModelCheck check;
    check.choice = ip.rigid ? "rigid" : "elastic (set in Impact/Shot)";
    if (!enabled || !ip.rigid)
      return check;
    if (ip.dynamic_target)
      {
        folder.log("pipeline: shot model not checked: the dynamic target is implemented for the rigid shot "
                   "only; the rigid shot is kept");
        check.choice = "rigid (not checked: dynamic target)";
        return check;
      }
    // The node that carries most of the averaged peak: largest w_k |peak_k|.
    const std::vector<double> w = node_weights(nodes.velocity, velocities);
    std::size_t top             = nodes.velocity.size() - 1;
    double carried              = -1;
    for (std::size_t k = 0; k < nodes.velocity.size(); ++k)
      if (w[k] * std::abs(nodes.result[k].peak_residual_stress_Pa) > carried)
        {
          carried = w[k] * std::abs(nodes.result[k].peak_residual_stress_Pa);
          top     = k;
        }
    ImpactParameters elastic  = ip;
    elastic.rigid             = false;
    const ImpactResult &rigid = nodes.result[top];
    const ImpactResult other  = runner.run({nodes.velocity[top]}, "shot model check (elastic shot)", elastic).front();
    check.runs                = 1;
    check.error               = relative_change(rigid, other);
    check.change              = check.error;
    const bool keep           = check.error <= tolerance / 3;
    char line[300];
    std::snprintf(line,
                  sizeof(line),
                  "pipeline: the elastic shot at V = %.4f m/s (the node of largest weight x |peak|) changes the "
                  "peak by %.2f %% (%.4g to %.4g Pa): %s",
                  nodes.velocity[top],
                  100 * check.error,
                  rigid.peak_residual_stress_Pa,
                  other.peak_residual_stress_Pa,
                  keep ? "the rigid shot is kept (within Tolerance/3)"
                       : "beyond Tolerance/3, every node is recomputed with the elastic shot");
    folder.log(line);
    if (keep)
      {
        check.choice = "rigid";
        return check;
      }
    ip.rigid       = false;
    check.switched = true;
    check.choice   = "elastic";
    recompute_nodes(nodes, "elastic shot", ip, runner);
    check.error = 0; // the nodes are now elastic
    return check;
  }

  ModelCheck check_discretisation(const ImpactParameters &ip,
                                  double v_mean,
                                  const ImpactResult &mean,
                                  bool print_average,
                                  NodeRunner &runner)
  {
    // 1.5 times the cells per contact radius (a full refinement would
    // quadruple the unknowns); Richardson with the assumed order 2 turns the
    // change into the coarse mesh's error: e = d / (1 - (c/f)^2).
    ModelCheck check;
    ImpactParameters finer         = ip;
    finer.cells_per_contact_radius = static_cast<int>(std::lround(1.5 * ip.cells_per_contact_radius));
    const auto fine                = runner.run(
      {v_mean},
      "discretisation check (" + std::to_string(finer.cells_per_contact_radius) + " cells per contact radius)",
      finer);
    check.runs       = 1;
    auto profile     = [&](const ImpactResult &r) {
      return print_average ? r.sigma_rr_print_average_Pa : r.sigma_rr_centre_Pa;
    };
    const double m_fine = profile_metrics(fine[0].depth_m, profile(fine[0])).peak_stress_Pa;
    const double m_mean = profile_metrics(mean.depth_m, profile(mean)).peak_stress_Pa;
    const double ratio  = static_cast<double>(ip.cells_per_contact_radius) / finer.cells_per_contact_radius;
    if (m_fine != 0)
      check.error = std::abs(m_mean - m_fine) / std::abs(m_fine) / (1 - ratio * ratio);
    check.choice = "checked against " + std::to_string(finer.cells_per_contact_radius) + " cells per contact radius";
    return check;
  }
} // namespace usp::coupling
