#pragma once
// Calibration targets and the objective (docs/theory_calibration.md).
//
// A summary target k compares a figure y_k of the simulated sample impacts
// (mean over the R replicas) with the target value t_k of uncertainty s_k:
//     two-sided:    J_k = ((y_k - t_k) / S_k)^2,
//     lower bound:  J_k = (min(0, y_k - t_k) / S_k)^2   ("more than t_k"),
//     upper bound:  J_k = (max(0, y_k - t_k) / S_k)^2,
// S_k^2 = s_k^2 + e_k^2, e_k the standard error of the replica mean (the
// replicas' sample variance / R; 0 for R = 1): the simulation's own noise.
// An impact-set target compares the n measured values a (a tracks CSV
// through the estimator of `usp measure`) with the pooled values b of the
// simulated chamber filmed by the virtual camera with the same settings
// and the same estimator, by the two-sample Anderson-Darling statistic
// (Scholz and Stephens 1987, measure/comparison.h):
//     J_k = A2(a, b),   E[A2] = 1 when a and b come from one distribution,
// so every term is about 1 at a fit that is right within the target's noise,
// like a chi-square term of one degree of freedom; A2 weights the tails
// and stays valid for tens of values (the study's experiment had 46).
// The objective is J = sum_k J_k.
#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <string>
#include <vector>

#include "dynamics/chamber_parameters.h"
#include "dynamics/simulation.h"
#include "measure/tracks.h"

namespace usp::calibration
{
  inline constexpr unsigned max_targets = 12;

  enum class Quantity
  {
    impact_rate,          // 1/s
    impact_count,         // in 'Time' s: the rate times it
    mean_normal_velocity, // m/s
    share_velocity_above, // fraction with Vz > Threshold (m/s)
    share_velocity_below, // fraction with Vz < Threshold (m/s)
    share_angle_below,    // fraction with angle < Threshold (deg)
    share_angle_above,    // fraction with angle > Threshold (deg)
    mean_angle,           // deg
    coverage,             // covered share after 'Time' s (from the warm-up)
    impact_set            // a measured impact set (tracks CSV)
  };

  enum class Bound
  {
    two_sided,
    lower_bound,
    upper_bound
  };

  /// The camera and estimator of an impact-set target, applied alike to the
  /// tracks file and to the simulated chamber.
  struct CameraTarget
  {
    std::string tracks_file;
    double position_scale = 1.0;
    bool compare_angle    = false; // false: normal velocity
    unsigned cameras      = 1;
    double frame_rate     = 1000; // Hz
    double noise          = 0;    // m
    double recording      = 0;    // s from the warm-up (0: to the end of the run)
    measure::EstimatorSettings estimator;
  };

  struct Target
  {
    std::string label;
    Quantity quantity = Quantity::impact_rate;
    Bound bound       = Bound::two_sided;
    double value = 0, sigma = 1; // unit of the quantity
    double threshold = 0;        // m/s or deg
    double time      = 0;        // s (impact count, coverage)
    CameraTarget camera;
    std::vector<double> measured; // impact set: the measured values (m/s or deg)
    std::string unit() const;
  };

  void declare_targets(dealii::ParameterHandler &prm);
  /// Reads subsection Calibration's targets (PRM at the top level); reads
  /// and measures the tracks files. CHAMBER: the scene's parameters (the
  /// sample height of the estimator, the run window). InputError naming the
  /// entry on bad input; at least one target.
  std::vector<Target> parse_targets(dealii::ParameterHandler &prm, const dynamics::ChamberParameters &chamber);

  /// One chamber replica as the targets see it.
  struct ReplicaValues
  {
    std::vector<double> summary;              // per target (impact set: unused)
    std::vector<std::vector<double>> filmed;  // per target: impact set values (others empty)
    std::size_t sample_impacts = 0;
  };

  /// The figure of a summary target from the true impacts after the warm-up.
  double summary_value(const Target &t,
                       const std::vector<dynamics::SampleImpact> &impacts,
                       const dynamics::ChamberParameters &p);

  /// The values of an impact-set target from measured impacts.
  std::vector<double> impact_set_values(const Target &t, const std::vector<measure::MeasuredImpact> &m);

  /// Per-target terms J_k over the replicas in USE (indices, repeats allowed);
  /// VALUES and MEASURED (per target) replace the targets' own (bootstrap).
  std::vector<double> objective_terms(const std::vector<Target> &targets,
                                      const std::vector<ReplicaValues> &replicas,
                                      const std::vector<unsigned> &use,
                                      const std::vector<double> &values,
                                      const std::vector<std::vector<double>> &measured);
  /// The replica mean of each summary target (impact set: the mean of the pooled values).
  std::vector<double> simulated_figures(const std::vector<Target> &targets,
                                        const std::vector<ReplicaValues> &replicas);

  const char *to_string(Quantity q);
  const char *to_string(Bound b);
} // namespace usp::calibration
