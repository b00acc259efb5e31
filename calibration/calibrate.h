#pragma once
// `usp calibrate`: fits free chamber parameters to targets
// (docs/theory_calibration.md).
//
// Objective J(theta) = sum_k J_k (targets.h) of the replica-averaged chamber
// at theta. Noise: the R replicas use the seeds s, s+1, ..., s+R-1 at every
// theta (common random numbers: the same initial states and camera noise),
// so differences of J between parameter sets are not drowned by seed noise.
//
// Search, in unit coordinates u in [0, 1]^d (free_parameters.h):
//   1. pre-scan: a grid of P points per parameter (d <= 2) or a Latin
//      hypercube of P d points, all replicas of all points at once;
//   2. NLopt's derivative-free local optimiser with bounds (default Sbplx,
//      Rowan's subplex; or COBYLA, BOBYQA, Nelder-Mead) from the best scan
//      point, its step one scan spacing;
//   3. 2d axial points at +-h around the best one, for the curvature.
// Best fit: the minimum of a locally weighted quadratic fit of J over the
// evaluated points near the bottom (J <= J_min + max(9, J_min)), weights
// exp(-|u - c|^2 / (2 h^2)) about the centre c
// (the best point, then the fit's minimum, twice): J is noisy at small
// scales even with common random numbers (chaotic trajectories), and the fit
// averages that noise over the neighbourhood.
// Uncertainty: bootstrap, B resamples; each draws the summary targets'
// values from N(t_k, s_k^2), resamples the measured impact sets with
// replacement and the R replicas with replacement, recomputes J at every
// evaluated point (no new chamber runs) and refits; std = the spread of the
// B fits. Constraint: the fit's Hessian H (unit coordinates): covariance
// 2 H^-1 (J is a -2 log L), correlations, and the eigen-decomposition of
// H, a direction being flat when its 1-sigma half-width sqrt(2 / lambda)
// exceeds half the range (or lambda <= 0).
#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <string>
#include <vector>

#include "calibration/chamber_runs.h"
#include "calibration/free_parameters.h"
#include "calibration/targets.h"
#include "common/parameters.h"
#include "common/run_folder.h"

namespace usp::calibration
{
  struct CalibrationSettings
  {
    std::vector<FreeParameter> parameters;
    std::vector<Target> targets;
    unsigned replicas        = 2;
    unsigned threads         = 0;
    unsigned scan_points     = 7;
    std::string optimiser    = "sbplx"; // sbplx|cobyla|bobyqa|neldermead|none
    unsigned max_evaluations = 30;
    double tolerance         = 0.01; // unit coordinates
    double design_step       = 0.06; // axial points, unit coordinates
    double bandwidth         = 0.15; // of the quadratic fit, unit coordinates
    unsigned bootstrap       = 200;
    double misfit_tolerance  = 3; // sigma: a target is met within it
  };

  struct Evaluation
  {
    std::vector<double> unit, values;
    std::string stage; // scan, optimiser, design
    bool ok = true;
    std::string failure;
    std::vector<ReplicaValues> replicas;
    std::vector<double> terms, figures;
    double objective = 0;
    double wall      = 0; // s, the slowest replica
  };

  struct CalibrationResult
  {
    std::vector<Evaluation> evaluations;
    std::vector<double> best, best_unit, std, std_hessian; // per parameter
    std::vector<double> optimiser_best;                      // the optimiser's own best point
    double objective = 0;                                    // of the nearest evaluated point's... see fit
    double fitted_objective = 0;                             // the quadratic fit's minimum
    std::vector<double> figures, terms, misfit_sigma;        // per target, at the evaluation nearest to the fit
    std::vector<bool> met;
    std::vector<double> hessian, correlation, eigenvalues, eigenvectors, half_widths; // d x d (row-major), d
    std::vector<bool> flat;
    std::vector<double> bootstrap_values; // B x d
    std::size_t chamber_runs = 0, failed_runs = 0;
    double wall_seconds = 0;
    std::uint64_t seed  = 0;
    std::string optimiser_message;
  };

  void declare_calibration_parameters(dealii::ParameterHandler &prm);
  /// Reads and checks everything (also the chamber, at the scene's values).
  CalibrationSettings parse_calibration_parameters(dealii::ParameterHandler &prm);

  /// Runs the calibration. PRM is changed during the run (the free entries)
  /// and restored at the end. LOG may be null.
  CalibrationResult
    calibrate(dealii::ParameterHandler &prm, const CalibrationSettings &settings, std::uint64_t seed, RunFolder *log);

  usp::Subcommand calibrate_subcommand();
} // namespace usp::calibration
