// Stage 2 of the pipeline: the velocity nodes (velocity_nodes.h).
#include "coupling/velocity_nodes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "coupling/node_store.h"

namespace usp::coupling
{
  using impact_fe::ImpactResult;

  const std::vector<double> &VelocityNodes::profile(std::size_t k) const
  {
    return print_average ? result[k].sigma_rr_print_average_Pa : result[k].sigma_rr_centre_Pa;
  }

  double VelocityNodes::scale() const
  {
    double s = 0;
    for (std::size_t k = 0; k < result.size(); ++k)
      for (const double x : profile(k))
        s = std::max(s, std::abs(x));
    return s > 0 ? s : 1.0;
  }

  void VelocityNodes::insert(const std::vector<double> &vs, const std::vector<ImpactResult> &rs)
  {
    for (std::size_t i = 0; i < vs.size(); ++i)
      {
        const auto at = std::lower_bound(velocity.begin(), velocity.end(), vs[i]) - velocity.begin();
        velocity.insert(velocity.begin() + at, vs[i]);
        result.insert(result.begin() + at, rs[i]);
      }
  }

  std::vector<double> VelocityNodes::computed_velocities() const
  {
    std::vector<double> v;
    for (const double x : velocity)
      if (x != yield_velocity) // the elastic node is not a run
        v.push_back(x);
    return v;
  }

  ImpactResult elastic_node(const ImpactResult &template_result, double v_yield)
  {
    ImpactResult elastic        = template_result;
    elastic.impact_velocity_m_s = v_yield;
    for (auto *p : {&elastic.sigma_rr_centre_Pa,
                    &elastic.sigma_zz_centre_Pa,
                    &elastic.sigma_rr_print_average_Pa,
                    &elastic.peeq_centre})
      std::fill(p->begin(), p->end(), 0.0);
    elastic.peak_residual_stress_Pa = elastic.depth_of_peak_m = elastic.compressive_depth_m = 0;
    elastic.print_diameter_m = elastic.print_depth_m = 0;
    elastic.restitution                              = 1;
    elastic.wall_time_s                              = 0;
    return elastic;
  }

  std::vector<double> initial_node_velocities(const ImpactDistribution &d, double v_yield, int count)
  {
    const auto &sorted = d.sorted_velocity;
    const double v_max = d.max_velocity();
    std::vector<double> initial;
    const double v_low = std::max(2 * v_yield, quantile(sorted, 0.01));
    if (v_max > v_low)
      {
        for (int k = 0; k < count; ++k)
          {
            const double q = static_cast<double>(k) / (count - 1);
            const double v = k == 0 ? v_low : quantile(sorted, 0.01 + 0.99 * q);
            if (initial.empty() || v > initial.back() * 1.02)
              initial.push_back(v);
          }
        if (initial.back() < v_max)
          initial.back() = v_max;
      }
    else
      initial.push_back(std::max(v_max, 1.01 * v_yield));
    return initial;
  }

  VelocityNodes compute_velocity_nodes(const ImpactDistribution &d,
                                       const impact_fe::ImpactParameters &ip,
                                       const NodeRefinement &pp,
                                       NodeRunner &runner,
                                       RunFolder &folder)
  {
    VelocityNodes nodes;
    nodes.print_average  = pp.print_average;
    const double v_yield = impact_fe::johnson_yield_velocity(ip);
    nodes.yield_velocity = v_yield;
    const std::vector<double> initial = initial_node_velocities(d, v_yield, pp.initial_nodes);
    nodes.insert(initial, runner.run(initial, "initial node", ip));
    if (v_yield < nodes.velocity.front())
      nodes.insert({v_yield}, {elastic_node(nodes.result.front(), v_yield)});

    // Leaves: the intervals between neighbouring nodes (velocity_nodes.h).
    struct Interval
    {
      double a, b, error;
      bool checked; // error measured or predicted from a measured parent
      double bound; // the error measured on the interval it came from (1: none)
    };
    const bool averaged_criterion = pp.averaged_criterion;
    std::vector<Interval> leaves;
    for (std::size_t k = 0; k + 1 < nodes.velocity.size(); ++k)
      leaves.push_back({nodes.velocity[k], nodes.velocity[k + 1], 1.0, false, 1.0});
    auto contribution = [&](const Interval &i) { return d.share_in(i.a, i.b) * i.error; };
    auto total_error  = [&]() {
      double e = 0;
      for (const auto &i : leaves)
        e += contribution(i);
      return e;
    };
    int runs_at_nodes  = static_cast<int>(initial.size());
    int rounds         = 0;
    bool tolerance_met = true;
    char line[300];
    while (true)
      {
        // The intervals to check this round.
        std::vector<std::size_t> marked;
        for (std::size_t k = 0; k < leaves.size(); ++k)
          if (d.share_in(leaves[k].a, leaves[k].b) > 0 && !leaves[k].checked)
            marked.push_back(k);
        if (averaged_criterion)
          {
            if (total_error() <= pp.tolerance)
              break;
            // Doerfler marking: the largest contributions until the rest
            // sums to at most half the tolerance.
            std::vector<std::size_t> order(leaves.size());
            std::iota(order.begin(), order.end(), 0);
            std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
              return contribution(leaves[x]) > contribution(leaves[y]);
            });
            marked.clear();
            double rest = total_error();
            for (const std::size_t k : order)
              {
                if (rest <= pp.tolerance / 2 || contribution(leaves[k]) <= 0)
                  break;
                marked.push_back(k);
                rest -= contribution(leaves[k]);
              }
          }
        else
          std::sort(marked.begin(), marked.end(), [&](std::size_t x, std::size_t y) {
            return d.share_in(leaves[x].a, leaves[x].b) > d.share_in(leaves[y].a, leaves[y].b);
          });
        if (marked.empty())
          break;
        const int budget = pp.maximum_nodes - runs_at_nodes;
        if (budget <= 0)
          {
            tolerance_met = false;
            break;
          }
        if (static_cast<int>(marked.size()) > budget)
          marked.resize(budget);
        std::vector<double> mids;
        for (const std::size_t k : marked)
          mids.push_back(0.5 * (leaves[k].a + leaves[k].b));
        const auto results = runner.run(mids, "refinement " + std::to_string(++rounds), ip);
        runs_at_nodes += mids.size();
        const double s = nodes.scale();
        std::vector<Interval> halves;
        for (std::size_t i = 0; i < mids.size(); ++i)
          {
            Interval &leaf = leaves[marked[i]];
            const std::size_t ka =
              std::lower_bound(nodes.velocity.begin(), nodes.velocity.end(), leaf.a) - nodes.velocity.begin();
            const auto &ra = nodes.profile(ka), &rb = nodes.profile(ka + 1);
            const auto &rm      = pp.print_average ? results[i].sigma_rr_print_average_Pa : results[i].sigma_rr_centre_Pa;
            const double lambda = (mids[i] - leaf.a) / (leaf.b - leaf.a);
            double e            = 0;
            for (std::size_t j = 0; j < rm.size(); ++j)
              e = std::max(e, std::abs(rm[j] - ((1 - lambda) * ra[j] + lambda * rb[j])));
            e /= s;
            const double share        = d.share_in(leaf.a, leaf.b);
            const bool bisect_further = !averaged_criterion && e > pp.tolerance;
            std::snprintf(line,
                          sizeof(line),
                          "  interval [%.4f, %.4f] m/s (%.1f %% of impacts): interpolation error %.2f %% "
                          "(share x error %.3f %%)%s",
                          leaf.a,
                          leaf.b,
                          100 * share,
                          100 * e,
                          100 * share * e,
                          bisect_further ? ", bisected" : "");
            folder.log_file_only(line);
            // The halves: unchecked if the interval failed the pointwise
            // check, else the measured error (every profile) or its h^2
            // prediction (averaged profile).
            const double half_error = bisect_further ? 1.0 : (averaged_criterion ? e / 4 : e);
            const double half_bound = bisect_further ? 1.0 : e;
            halves.push_back({mids[i], leaf.b, half_error, !bisect_further, half_bound});
            leaf.b       = mids[i];
            leaf.error   = half_error;
            leaf.checked = !bisect_further;
            leaf.bound   = half_bound;
          }
        leaves.insert(leaves.end(), halves.begin(), halves.end());
        std::sort(leaves.begin(), leaves.end(), [](const Interval &x, const Interval &y) { return x.a < y.a; });
        nodes.insert(mids, results);
      }
    if (averaged_criterion && total_error() > pp.tolerance)
      tolerance_met = false;
    if (!averaged_criterion)
      for (const auto &l : leaves)
        if (d.share_in(l.a, l.b) > 0 && !l.checked)
          tolerance_met = false;
    // The interpolation error of the average: each impact carries the
    // error of its interval (an unchecked interval counts at 1).
    nodes.interpolation_error = total_error();
    for (const auto &l : leaves)
      nodes.interpolation_bound += d.share_in(l.a, l.b) * l.bound;
    nodes.interpolation_tolerance_met = tolerance_met;
    nodes.runs                        = runs_at_nodes;
    return nodes;
  }
} // namespace usp::coupling
