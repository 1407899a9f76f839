#pragma once
// The live view's observer of a scan (pipeline/scan_events.h): it copies what the page needs into
// the LiveState, a bounded amount per event, and returns. Over an adaptive scan it sees every
// pass in turn; frames and images are numbered across the passes.

#include <chrono>

#include "live/live_state.h"
#include "pipeline/scan_events.h"

namespace povscan::live {

/// The path entry of `frame` (its pose relative to the part), in scan `scan`, with the arm's
/// joints if given.
PathFrame PathFrameOf(const pipeline::SessionFrame& frame,
                      const std::string& scan,
                      const std::array<double, 6>* joints);

/// Feeds `state` from a scan's events.
class LiveObserver : public pipeline::ScanObserver {
 public:
  /// `state` must outlive the observer; `coverage_step_mm` is the scene's coverage sample step.
  LiveObserver(LiveState* state, double coverage_step_mm);
  void OnScanStarted(const pipeline::ScanStartedEvent& e) override;
  void OnFramePlanned(const pipeline::FramePlannedEvent& e) override;
  void OnImageRendered(const pipeline::ImageRenderedEvent& e) override;
  void OnProfileExtracted(const pipeline::ProfileExtractedEvent& e) override;
  void OnPointsAdded(const pipeline::PointsAddedEvent& e) override;
  void OnNote(const pipeline::NoteEvent& e) override;
  void OnDone(const pipeline::DoneEvent& e) override;

 private:
  void FlushFrames();

  LiveState* state_;
  double coverage_step_;
  std::string scan_;
  int frame_offset_{0}, image_offset_{0}, images_done_{0};
  std::vector<PathFrame> pending_frames_;
  std::chrono::steady_clock::time_point last_coverage_{};
};

}  // namespace povscan::live
