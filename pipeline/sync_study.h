#pragma once
// povscan sync-study: how much cloud registration error each latching mode costs, with and
// without interpolation, at several scan speeds (the paper's section 2 question).
//
// To isolate synchronisation, the study triangulates the exact stripe (the ground-truth laser-plane
// points of every frame, from cloud/ground_truth.h) rather than rendered images: each point p_P is
// placed with the latched pose and compared with where it truly is. Extraction error does not mix
// in; `povscan scan --sync tcp` measures the same chain on rendered images.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// What to sweep.
struct SyncStudyOptions {
  std::vector<double> speeds_mm_s{10, 50, 100};
  std::vector<sync::LatchMode> modes{
      sync::LatchMode::kInterrupt, sync::LatchMode::kReact, sync::LatchMode::kSig};
  int column_step{8};   ///< Use every n-th sensor column of the true stripe.
  bool progress{true};  ///< One line per run on stderr.
};

/// One (speed, mode, interpolation) cell.
struct SyncStudyRow {
  double speed_mm_s{0};
  std::string mode;
  bool interpolate{false};
  double latency_ms{0};                 ///< Latency correction applied.
  size_t frames{0}, frames_flagged{0};  ///< Frames, and frames that got no pose.
  size_t triggers{0}, latched{0};       ///< Probe pulses, and locations latched.
  size_t points{0};                     ///< Points compared.
  double rms_mm{0}, p95_mm{0}, max_mm{0};
  double predicted_mm{0};  ///< speed x the mode's worst latch delay (1 ms or one 16 ms cycle).
};

/// Runs the sweep over loopback TCP; writes DIR/sync_study.csv, .md and sync_study.png.
std::vector<SyncStudyRow> RunSyncStudy(const SceneConfig& config,
                                       const std::filesystem::path& dir,
                                       const SyncStudyOptions& options);

}  // namespace povscan::pipeline
