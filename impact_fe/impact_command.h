#pragma once
// `usp impact FILE.prm`: one impact, or a sweep over 'Velocities'.
#include "common/parameters.h"

namespace usp::impact_fe
{
  /// name "impact", default output folder "impact-output".
  usp::Subcommand impact_subcommand();
} // namespace usp::impact_fe
