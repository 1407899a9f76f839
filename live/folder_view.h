#pragma once
// A finished scan folder loaded for `povscan view`: its session (frames, images), cloud.ply with
// point_errors.f32, profiles.csv, joints.csv, coverage.png, report.json and notes, into a
// LiveState that the server then serves exactly as it serves a running scan.

#include <filesystem>

#include "live/live_state.h"

namespace povscan::live {

/// What was loaded.
struct FolderSummary {
  int frames{0}, images{0};
  size_t points{0};    ///< In cloud.ply.
  int profiles{0};     ///< Images with a profile in profiles.csv.
  bool errors{false};  ///< point_errors.f32 matched the cloud.
};

/// Loads scan folder `dir` into `state`. Throws Error naming the folder if it is not a scan
/// folder (no session.json; for an adaptive scan's folder, the message names its passes).
FolderSummary LoadFolder(const std::filesystem::path& dir, LiveState* state);

}  // namespace povscan::live
