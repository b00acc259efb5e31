#pragma once
// `usp patch`: a square patch of the sample struck by the chamber's impacts
// in time order (docs/theory_patch.md). The patch model is
// impact_fe/patch/patch_model.h; this folder couples it to the chamber.
#include "common/parameters.h"

namespace usp::coupling::patch
{
  usp::Subcommand patch_subcommand();
} // namespace usp::coupling::patch
