#pragma once
// Stage 3c of the pipeline (docs/architecture.md, docs/theory_pipeline.md):
// the share of the error budget that comes from the calibrated chamber
// parameters' uncertainty. The entries P_1..P_m (one calibrated value, e.g.
// the four restitution thresholds V0) are shifted together by -s and +s (s
// the calibration's standard deviation), the chamber reruns at each with the
// same seed (common random numbers), and its impacts V^-_i, V^+_i are
// averaged with the same node profiles (no new impact model runs, except a
// node at the largest velocity if a shifted record reaches more than 2 %
// beyond the last node):
//
//     <sigma>^+-(z) = sum_k W^+-_k sigma(z; v_k) + <D>(z)
//     e_cal = |peak^+ - peak^-| / (2 |peak|)
//
// (<D> the oblique impacts' 3D change of the central record, held fixed;
// peak the central averaged peak). The compressive depth's share is
// reported the same way; e_cal enters the budget as "calibration".
#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

#include "common/json.h"
#include "common/parameters.h"
#include "coupling/impact_average.h"
#include "coupling/node_runner.h"
#include "coupling/pipeline.h"
#include "coupling/velocity_nodes.h"
#include "dynamics/chamber_parameters.h"

namespace usp::coupling
{
  struct CalibrationParameters
  {
    std::vector<std::string> entries; // chamber entry paths, e.g. "Restitution/V0 shot"
    double standard_deviation = 0;    // in the entries' unit; 0: off
    std::string method        = "rerun";
  };

  /// Declares subsection "Calibration uncertainty" (inside Pipeline).
  void declare_calibration_parameters(dealii::ParameterHandler &prm);
  /// Reads it (inside Pipeline).
  CalibrationParameters parse_calibration_parameters(dealii::ParameterHandler &prm);
  /// At the top level of PRM: every entry exists under Chamber/ and its value
  /// -+ the deviation stays in its declared range; InputError naming them
  /// otherwise.
  void check_calibration_parameters(const CalibrationParameters &c, dealii::ParameterHandler &prm);

  struct CalibrationUncertainty
  {
    bool done                 = false;
    double standard_deviation = 0;
    std::string entries;                            // comma list, for the records
    std::vector<double> central_values;             // entries' values
    std::vector<double> velocities_minus, velocities_plus; // m/s, the shifted chambers' sample impacts
    int nodes_added = 0;                            // nodes added beyond the last one
    ProfileMetrics minus, plus;                     // averaged, with the central 3D change
    double peak_relative_error  = 0;                // e_cal
    double depth_relative_error = 0;                // same for the compressive depth
  };

  /// Reruns the chamber at the shifted values into ctx.folder/chamber_calibration_minus
  /// and _plus (each with REPLICAS replicas); may add a node to NODES. PRM
  /// (top level) is restored after each shifted parse.
  CalibrationUncertainty rerun_calibrated_chamber(const CalibrationParameters &c,
                                                  const dynamics::ChamberParameters &chamber,
                                                  int replicas,
                                                  const impact_fe::ImpactParameters &ip,
                                                  VelocityNodes &nodes,
                                                  NodeRunner &runner,
                                                  usp::RunContext &ctx);

  /// The shifted averages and e_cal with the final nodes, against CENTRAL
  /// (its 3D change CHANGE added to both).
  void average_calibration(CalibrationUncertainty &c,
                           const VelocityNodes &nodes,
                           const ImpactAverage &central,
                           const std::vector<double> &change);

  /// The summary.json keys (calibration_...) and the report.md paragraph.
  void add_calibration_summary(JsonObject &s, const CalibrationUncertainty &c);
  std::string calibration_report(const CalibrationUncertainty &c);
} // namespace usp::coupling
