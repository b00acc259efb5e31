#pragma once
// `usp impact3d`: one oblique 3D impact (impact_3d.h), under mpirun -np K.
#include "common/parameters.h"

namespace usp::impact_fe::three_d
{
  Subcommand impact_3d_subcommand();
} // namespace usp::impact_fe::three_d
