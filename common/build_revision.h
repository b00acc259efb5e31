#pragma once
// The git revision of the source tree this binary was built from, stamped
// at BUILD time (cmake/stamp_revision.cmake, run by the usp_revision_stamp
// target on every build; a new commit recompiles only its one generated
// source): "1a2b3c4d5e6f" (12 hex digits), "1a2b3c4d5e6f-dirty" (tracked
// files differed from that commit when it was built), or "unknown" (no git).
namespace usp
{
  const char *git_revision();
} // namespace usp
