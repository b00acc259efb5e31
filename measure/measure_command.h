#pragma once
// `usp measure`: measuring like the experiment (model.md section 3,
// docs/theory_measure.md). Modes: virtual camera (the chamber filmed, the
// estimator's bias against the true impacts per frame rate), tracks (a
// tracks CSV into impacts), compare (two impact sets: histograms with
// bootstrap bands, KS and AD tests, largest velocity), coverage image (a PGM
// of the peened sample against the simulated coverage).
#include <deal.II/base/parameter_handler.h>

#include "common/parameters.h"
#include "measure/tracks.h"

namespace usp::measure
{
  /// Declares the chamber's sections (coupling/chamber_stage.h) and Measure.
  void declare_measure_parameters(dealii::ParameterHandler &prm);

  usp::Subcommand measure_subcommand();
} // namespace usp::measure
