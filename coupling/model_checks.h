#pragma once
// Stage 3 of the pipeline (docs/architecture.md): the checks of the impact
// model's choices. Each runs the cheaper model against the costlier one at
// one velocity, keeps the cheaper one when the relative change of the peak
// residual stress
//
//     c = |peak_cheap - peak_costly| / |peak_costly|
//
// is within its share of the tolerance (Tolerance/3), and reports c as its
// part of the error budget; beyond it, the costlier model is taken (and c
// is then 0, or the remaining error of the better model).
//
//   resolution:     cells per contact radius climbing 3, 4, 6, ..., 32 at the
//                   mean velocity until c <= Tolerance/3 (Impact resolution =
//                   from tolerance);
//   discretisation: 1.5 times the cells per contact radius at the mean
//                   velocity, Richardson with order 2: e = c / (1 - (2/3)^2);
//   target inertia: the quasi-static against the dynamic (Newmark) target at
//                   the fastest node (shortest contact, largest strain rate);
//   shot model:     the rigid against the elastic shot at the node that
//                   carries most of the averaged peak, the largest
//                   w_k |peak_k| (w_k the node's interpolation weight in the
//                   average). Not the fastest node: the elastic shot's
//                   relative change falls with the velocity (Ti-6Al-4V 26 %
//                   at 2 m/s, 7 % at 10 m/s, docs/performance.md), so the
//                   fastest node would understate it for the average.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "coupling/node_runner.h"
#include "coupling/velocity_nodes.h"

namespace usp::coupling
{
  struct ModelCheck
  {
    std::string choice;                              // what was chosen, in words
    double error = std::numeric_limits<double>::quiet_NaN(); // its share of the error (NaN: not checked)
    double change = std::numeric_limits<double>::quiet_NaN(); // the measured c (NaN: not checked)
    bool switched = false;                           // the costlier model was taken
    int runs      = 0;                               // impact model runs of the check
  };

  /// The coarsest rung of the resolution ladder whose peak at V_MEAN is
  /// within TOLERANCE/3 of the next finer one; sets ip.cells_per_contact_radius.
  ModelCheck choose_resolution(impact_fe::ImpactParameters &ip,
                               double v_mean,
                               double tolerance,
                               NodeRunner &runner,
                               RunFolder &folder);

  /// The quasi-static target against the dynamic one at the fastest node;
  /// beyond TOLERANCE/3 every node is recomputed with the dynamic target
  /// (ip.dynamic_target set, NODES replaced).
  ModelCheck check_target_inertia(impact_fe::ImpactParameters &ip,
                                  VelocityNodes &nodes,
                                  double tolerance,
                                  bool enabled,
                                  NodeRunner &runner,
                                  RunFolder &folder);

  /// The rigid shot against the elastic one at the node of largest
  /// w_k |peak_k| (weights of VELOCITIES); beyond TOLERANCE/3 every node is
  /// recomputed with the elastic shot (ip.rigid = false, NODES replaced).
  /// Not checked (error NaN) when disabled, when Impact/Shot/Rigid = false
  /// already, or with the dynamic target (rigid shot only).
  ModelCheck check_shot_model(impact_fe::ImpactParameters &ip,
                              VelocityNodes &nodes,
                              const std::vector<double> &velocities,
                              double tolerance,
                              bool enabled,
                              NodeRunner &runner,
                              RunFolder &folder);

  /// The mean-velocity impact with 1.5 times the cells per contact radius
  /// against MEAN (the result at V_MEAN on the pipeline's mesh).
  ModelCheck check_discretisation(const impact_fe::ImpactParameters &ip,
                                  double v_mean,
                                  const impact_fe::ImpactResult &mean,
                                  bool print_average,
                                  NodeRunner &runner);
} // namespace usp::coupling
