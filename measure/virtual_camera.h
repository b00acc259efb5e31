#pragma once
// A virtual camera on the chamber simulation (model.md section 3): the same
// lens on simulated and measured shot.
//
// Frame k of a camera at frame rate f is taken at t_k = t_0 + k/f. With an
// exposure tau the tracked position is the centroid of the streak, the mean
// of r(t) over [t_k - tau/2, t_k + tau/2], taken as the mean of M equally
// spaced sub-samples (midpoint rule; on a parabola the centroid lies
// g tau^2/24 below r(t_k), a constant that cancels in the differences).
// Camera 1 looks along y and gives (x, z); camera 2, at 90 degrees, looks
// along x and adds y. Each recorded coordinate gets independent Gaussian
// noise N(0, sigma^2) from a seeded generator. Each shot is one track (id =
// the shot id) over the whole recording; all shot are always in view.
//
// The true impacts (Simulation::impacts()) are matched to the measured ones
// of the same shot nearest in time, within one frame interval; bias =
// mean(V_measured - V_true) over the matched pairs, with its standard error.
#include <cstdint>
#include <vector>

#include "dynamics/simulation.h"
#include "measure/tracks.h"

namespace usp::measure
{
  struct CameraSetup
  {
    std::vector<double> frame_rates{1000}; // Hz: one recording per rate, in one run
    double exposure      = 0;              // s (0: instantaneous)
    unsigned sub_samples = 5;              // M (1 if exposure = 0)
    unsigned cameras     = 1;              // 1: (x, z); 2: (x, y, z)
    double noise         = 0;              // sigma, m
    double start = 0, end = 0;             // recording window, s
    std::uint64_t seed = 1;
  };

  /// Runs `sim` from its current time to setup.end (it must not be past
  /// setup.start) and returns, for each frame rate, the tracks of every shot.
  /// `progress(t)` is called now and then.
  std::vector<std::vector<Track>> record(dynamics::Simulation &sim,
                                         const CameraSetup &setup,
                                         const std::function<void(double)> &progress = {});

  /// The measured impacts against the true ones.
  struct BiasStatistics
  {
    double frame_rate       = 0; // Hz
    std::size_t true_count  = 0; // true impacts in the detectable window
    std::size_t detected    = 0; // measured impacts
    std::size_t matched     = 0;
    std::size_t false_count = 0; // measured, matched to no true impact
    double bias_mean        = 0; // m/s, mean(V_est - V_true), matched pairs
    double bias_sd          = 0; // m/s, standard deviation of V_est - V_true
    double bias_stderr      = 0; // m/s, bias_sd / sqrt(matched)
    double bias_median      = 0; // m/s, median of V_est - V_true
    double share_off_by_bin = 0; // share of matched pairs with |V_est - V_true| > 0.13 m/s (one bin)
    double angle_bias_mean  = 0; // deg, mean(theta_est - theta_true (3-D))
    double angle_bias_sd    = 0; // deg
    double theory_two_frame = 0; // m/s, g / f: the two-frame mean bias (uniform phase)
  };

  /// Window: true impacts with start + 2/f <= t <= end - 1/f count; a
  /// measured impact matched to a true one outside it is left out.
  BiasStatistics compare_with_truth(const std::vector<MeasuredImpact> &measured,
                                    const std::vector<dynamics::SampleImpact> &truth,
                                    double frame_rate,
                                    double start,
                                    double end,
                                    double gravity);

  /// Measured impacts as SampleImpacts (for dynamics::compute_statistics):
  /// velocity_before = (vx, vy or 0, Vz); y = `default_y` with one camera.
  std::vector<dynamics::SampleImpact> as_sample_impacts(const std::vector<MeasuredImpact> &m,
                                                        double default_y);
} // namespace usp::measure
