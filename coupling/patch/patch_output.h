#pragma once
// `usp patch`, the outputs of a run (docs/theory_patch.md): summary.json
// (the patch against the pipeline's average and the print superposition,
// the isotropic counterpart against the combined law), patch.h5 (the
// sequence, the profiles after each impact, the references), patch.png,
// the log's last line and the --test-output lines.
#include <functional>
#include <string>

#include "common/parameters.h"
#include "coupling/patch/patch_run.h"

namespace usp::coupling::patch
{
  /// Writes them on rank 0 (the other ranks return at once).
  void write_patch_outputs(const PatchParameters &p,
                           const PatchStudy &study,
                           RunContext &ctx,
                           const std::function<void(const std::string &)> &log);
} // namespace usp::coupling::patch
