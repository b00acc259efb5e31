#pragma once
// Stage 4 of the pipeline (docs/architecture.md): the average over the
// impacts and its sampling error.
//
//     <sigma>(z) = sum_k W_k sigma(z; v_k),  W_k = (1/N) sum_i lambda_k(V_i)
//
// (lambda_k the hat functions of the velocity nodes), plus the 3D change of
// the oblique impacts <D>(z) (oblique_impacts.h). The sampling error: B
// bootstrap resamples of the N impacts (drawn with the portable
// dynamics::uniform01, the same on every standard library) give the 2.5 %
// and 97.5 % quantiles of <sigma>(z) and the standard deviation s_p of the
// peak; the sampling error of the peak is 2 s_p / |peak| (the 3D part is not
// resampled).
#include <cstdint>
#include <random>
#include <vector>

#include "coupling/pipeline.h"
#include "coupling/velocity_nodes.h"

namespace usp::coupling
{
  struct ImpactAverage
  {
    std::vector<double> depth;   // m
    std::vector<double> weights; // W_k per node
    std::vector<double> sigma_rr_centre, sigma_zz_centre, sigma_rr_print_average, peeq_centre; // Pa, Pa, Pa, 1
    std::vector<double> axisymmetric; // the averaged profile before the 3D change, Pa
    bool print_average = true;
    double round_off_Pa = 0; // |sigma| below it is no compressive layer (pipeline.h)
    ProfileMetrics axisymmetric_metrics, metrics; // before and after the 3D change
    std::vector<double> band_low, band_high;      // bootstrap 2.5 % / 97.5 % quantiles, Pa
    double bootstrap_peak_std = 0;                // Pa
    double sampling_error     = 0;                // 2 s_p / |peak|

    /// The averaged profile that is reported (Pipeline/Stress profile), Pa.
    const std::vector<double> &selected() const
    {
      return print_average ? sigma_rr_print_average : sigma_rr_centre;
    }
  };

  /// The node profiles' average over VELOCITIES (no 3D change, no band).
  ImpactAverage average_over_impacts(const VelocityNodes &nodes, const std::vector<double> &velocities, double round_off_Pa);

  /// Adds the 3D change CHANGE (Pa per depth) to the selected profile.
  void add_oblique_change(ImpactAverage &average, const std::vector<double> &change);

  /// The bootstrap band and the sampling error (impact_average.h), SAMPLES
  /// resamples seeded with SEED; CHANGE is added to every resample.
  void bootstrap(ImpactAverage &average,
                 const VelocityNodes &nodes,
                 const std::vector<double> &velocities,
                 const std::vector<double> &change,
                 int samples,
                 std::uint64_t seed);

  /// A portable uniform index in [0, n) (dynamics::uniform01).
  std::size_t uniform_index(std::mt19937_64 &rng, std::size_t n);
} // namespace usp::coupling
