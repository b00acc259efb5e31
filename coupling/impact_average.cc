// Stage 4 of the pipeline: the average over the impacts (impact_average.h).
#include "coupling/impact_average.h"

#include <cmath>
#include <numeric>
#include <random>

#include "coupling/node_store.h"
#include "dynamics/simulation.h"

namespace usp::coupling
{
  std::size_t uniform_index(std::mt19937_64 &rng, std::size_t n)
  {
    return std::min(n - 1, static_cast<std::size_t>(dynamics::uniform01(rng) * n));
  }

  ImpactAverage average_over_impacts(const VelocityNodes &nodes, const std::vector<double> &velocities, double round_off_Pa)
  {
    ImpactAverage a;
    a.round_off_Pa  = round_off_Pa;
    a.print_average = nodes.print_average;
    a.depth         = nodes.result.front().depth_m;
    std::vector<std::vector<double>> prr, pzz, pavg, ppeeq;
    for (const auto &r : nodes.result)
      {
        prr.push_back(r.sigma_rr_centre_Pa);
        pzz.push_back(r.sigma_zz_centre_Pa);
        pavg.push_back(r.sigma_rr_print_average_Pa);
        ppeeq.push_back(r.peeq_centre);
      }
    a.weights                = node_weights(nodes.velocity, velocities);
    a.sigma_rr_centre        = combine_profiles(a.weights, prr);
    a.sigma_rr_print_average = combine_profiles(a.weights, pavg);
    a.sigma_zz_centre        = combine_profiles(a.weights, pzz);
    a.peeq_centre            = combine_profiles(a.weights, ppeeq);
    a.axisymmetric           = a.selected();
    a.axisymmetric_metrics   = profile_metrics(a.depth, a.axisymmetric, a.round_off_Pa);
    a.metrics                = a.axisymmetric_metrics;
    a.band_low.assign(a.depth.size(), 0.0);
    a.band_high.assign(a.depth.size(), 0.0);
    return a;
  }

  void add_oblique_change(ImpactAverage &a, const std::vector<double> &change)
  {
    std::vector<double> &s = a.print_average ? a.sigma_rr_print_average : a.sigma_rr_centre;
    for (std::size_t j = 0; j < s.size(); ++j)
      s[j] += change[j];
    a.metrics = profile_metrics(a.depth, s, a.round_off_Pa);
  }

  void bootstrap(ImpactAverage &a,
                 const VelocityNodes &nodes,
                 const std::vector<double> &velocities,
                 const std::vector<double> &change,
                 int samples,
                 std::uint64_t seed)
  {
    if (samples > 0)
      {
        std::vector<std::vector<double>> profiles;
        for (std::size_t k = 0; k < nodes.result.size(); ++k)
          profiles.push_back(nodes.profile(k));
        std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
        std::vector<std::vector<double>> at_depth(a.depth.size());
        std::vector<double> peaks;
        std::vector<double> resampled(velocities.size());
        for (int b = 0; b < samples; ++b)
          {
            for (auto &v : resampled)
              v = velocities[uniform_index(rng, velocities.size())];
            auto profile = combine_profiles(node_weights(nodes.velocity, resampled), profiles);
            for (std::size_t j = 0; j < profile.size(); ++j)
              profile[j] += change[j]; // the 3D part is not resampled
            for (std::size_t j = 0; j < a.depth.size(); ++j)
              at_depth[j].push_back(profile[j]);
            peaks.push_back(profile_metrics(a.depth, profile).peak_stress_Pa);
          }
        for (std::size_t j = 0; j < a.depth.size(); ++j)
          {
            a.band_low[j]  = quantile(at_depth[j], 0.025);
            a.band_high[j] = quantile(at_depth[j], 0.975);
          }
        const double mp = std::accumulate(peaks.begin(), peaks.end(), 0.0) / peaks.size();
        for (const double p : peaks)
          a.bootstrap_peak_std += (p - mp) * (p - mp);
        a.bootstrap_peak_std = std::sqrt(a.bootstrap_peak_std / std::max<std::size_t>(1, peaks.size() - 1));
      }
    a.sampling_error = a.metrics.peak_stress_Pa != 0 ? 2 * a.bootstrap_peak_std / std::abs(a.metrics.peak_stress_Pa) : 0;
  }
} // namespace usp::coupling
