#pragma once
// The scan as a stream of events. A scan publishes what happens, in order, to the observers that
// subscribed: the progress bar, the cloud writer, the report writer and the live view are each one
// observer. Events are delivered one at a time (never two at once) and in the order of the data
// flow: images in index order (frame-major, camera-minor), each image's profile before its points.
//
// An observer must return quickly and must not throw for a slow consumer: the live view copies
// what it needs into bounded queues. An exception from an observer stops the scan.

#include <filesystem>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "cloud/ground_truth.h"
#include "cloud/point_cloud.h"
#include "cloud/rejection.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/scan_session.h"
#include "planner/coverage.h"

namespace povscan::pipeline {

/// Running totals of a scan, updated before each PointsAdded event.
struct ScanTotals {
  int images{0};                          ///< Images of the scan.
  int images_done{0};                     ///< Images processed so far.
  size_t points{0};                       ///< Points so far.
  std::vector<size_t> points_per_camera;  ///< By camera index.
  int frames_flagged{0};                  ///< Frames without a latched pose (--sync tcp).
  cloud::StripeComparison stripe;         ///< Stripe-level comparison against the truth so far.
  bool robust{false};                     ///< The robust reconstruction is on.
  cloud::RejectionStats rejection;        ///< Its rejections by reason, judged by the truth.
  std::vector<double> errors;             ///< Per point, in cloud order (with ground truth).
  std::vector<bool> at_edge;  ///< Per point: at a depth edge of the truth (cloud::AtDepthEdges).
  std::optional<planner::CoverageAccumulator> coverage;  ///< With ground truth and coverage.
};

/// A scan (or one pass of an adaptive scan) begins: its plan is known, nothing is processed yet.
struct ScanStartedEvent {
  const ScanSession& session;  ///< Frames, images, window, settings.
  std::string name;            ///< "scan", or the pass's name ("stage1/pass_00").
  std::filesystem::path dir;   ///< Its folder.
};

/// One laser frame of the plan (emitted for every frame when the scan starts).
struct FramePlannedEvent {
  const SessionFrame& frame;    ///< Time, pass, pose.
  const robot::Joints* joints;  ///< The arm's joints at the frame (null without a robot).
};

/// A pass (raster) or turn (spiral) begins: its first frame is about to be delivered.
struct PassStartedEvent {
  int pass{0};         ///< Pass index in the plan.
  int first_frame{0};  ///< Its first frame.
};

/// An image is on disk: rendered now or reused from the cache.
struct ImageRenderedEvent {
  int image{0};              ///< Index in session.images.
  const SessionImage& info;  ///< Frame, camera, file.
  bool reused{false};        ///< From the cache.
};

/// An image's stripe was extracted.
struct ProfileExtractedEvent {
  int image{0};                              ///< Index in session.images.
  const SessionImage& info;                  ///< Frame, camera, file, rows.
  const cv::Mat& pixels;                     ///< What the extractor saw (CV_32FC1, full scale 1).
  const image_proc::StripeProfile& profile;  ///< One sample per sensor column.
  /// The true crossings per column (empty without ground truth).
  const std::vector<std::vector<cloud::TruthCrossing>>& truth;
  /// The ghosts expected per column (empty without ground truth or a part that reflects).
  const std::vector<std::vector<cloud::GhostCrossing>>& ghosts;
};

/// An image's stripe became points.
struct PointsAddedEvent {
  int image{0};                       ///< Index in session.images.
  int frame{0}, camera{0};            ///< Where they came from.
  const cloud::PointCloud& points;    ///< In the table frame (relative to the part).
  const std::vector<double>& errors;  ///< Per point against the truth (empty without it).
  const ScanTotals& totals;           ///< Including these points.
  /// The points the robust reconstruction rejected in this image (null when it is off).
  const cloud::RejectedPoints* rejected{nullptr};
};

/// Something the user should know: what the configuration cannot deliver, or a given setting
/// that is not used.
struct NoteEvent {
  std::string text;  ///< One sentence.
};

/// The scan ended; every image was processed.
struct DoneEvent {
  const ScanSession& session;     ///< With the render figures.
  const ScanTotals& totals;       ///< The final totals.
  double reconstruct_seconds{0};  ///< Wall time of the processing after the last render.
  double wall_seconds{0};         ///< Wall time of the whole scan, planning included.
};

/// Subscribes to a scan's events; every method does nothing by default.
class ScanObserver {
 public:
  virtual ~ScanObserver() = default;
  /// See ScanStartedEvent.
  virtual void OnScanStarted(const ScanStartedEvent&) {}
  /// See FramePlannedEvent.
  virtual void OnFramePlanned(const FramePlannedEvent&) {}
  /// See PassStartedEvent.
  virtual void OnPassStarted(const PassStartedEvent&) {}
  /// See ImageRenderedEvent.
  virtual void OnImageRendered(const ImageRenderedEvent&) {}
  /// See ProfileExtractedEvent.
  virtual void OnProfileExtracted(const ProfileExtractedEvent&) {}
  /// See PointsAddedEvent.
  virtual void OnPointsAdded(const PointsAddedEvent&) {}
  /// See NoteEvent.
  virtual void OnNote(const NoteEvent&) {}
  /// See DoneEvent.
  virtual void OnDone(const DoneEvent&) {}
};

/// The observers of one scan, and the delivery of events to them one at a time.
class ScanEvents {
 public:
  /// Adds an observer (not owned; it must outlive the scan). Null is ignored.
  void Subscribe(ScanObserver* observer) {
    if (observer) observers_.push_back(observer);
  }
  /// The observers, in subscription order.
  const std::vector<ScanObserver*>& observers() const { return observers_; }
  /// Calls `deliver(observer)` for every observer, under the delivery lock.
  template <typename Fn>
  void Emit(Fn&& deliver) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (ScanObserver* o : observers_) deliver(*o);
  }

 private:
  std::vector<ScanObserver*> observers_;
  std::mutex mutex_;
};

}  // namespace povscan::pipeline
