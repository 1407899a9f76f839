#pragma once
// Images -> stripe profiles -> points, as each image becomes ready: worker threads process images
// in parallel while povray renders the next ones, and the results are delivered to the scan's
// observers strictly in image order, so the cloud is the same whatever the timing.

#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "cloud/cross_selection.h"
#include "cloud/free_space.h"
#include "core/ray_caster.h"
#include "pipeline/scan_events.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// What every image of one scan is processed with.
struct ImageContext {
  const SceneConfig* config{nullptr};     ///< The scene (probe, sensor model).
  const ScanSession* session{nullptr};    ///< Frames, images, poses.
  std::filesystem::path dir;              ///< The scan folder.
  image_proc::ExtractorParams extractor;  ///< The extractor in effect.
  /// The robust reconstruction's parameters (the scene's); null when it is off.
  const cloud::RobustParams* robust{nullptr};
  bool sensor_model{false};         ///< Pass renders through config->sensor; keep DIR/sensor/*.tif.
  const RayCaster* truth{nullptr};  ///< The exact geometry; null: no ground truth.
  bool keep_pixels{false};          ///< Keep each image's pixels for ProfileExtractedEvent.pixels.
  std::vector<RigidTransform> true_poses;  ///< X_TP of every frame (the truth's poses).
  /// The probe the points are triangulated with: the scene's true probe, or the estimate of the
  /// session's calibration file (UsedSettings::calibration, CalibratedProbe).
  Probe probe;
  /// Per camera, what the robust reconstruction's foreshortening check compares a stripe's width
  /// with (from `probe`, the blur of the sensor model's PSF); empty when the check is off.
  std::vector<image_proc::StripeWidthReference> widths;
};

/// The context for the images of `session` in `dir`: its extractor, its sensor model, the truth
/// (kept only if the session compares with it), the frames' true poses and the probe to
/// triangulate with (read and checked from the session's calibration file, if it has one).
ImageContext MakeImageContext(const SceneConfig& config,
                              const ScanSession& session,
                              const std::filesystem::path& dir,
                              const RayCaster* truth);

/// The extractor parameters a scan of `config` uses: its `extractor:` block, the method given,
/// and, with a sensor model and no explicit background, the background estimated per column.
image_proc::ExtractorParams ExtractorFor(const SceneConfig& config,
                                         image_proc::ExtractorMethod method);

/// The per-image seed image `image` of a scan gives the sensor model (ApplySensor's image_seed).
inline uint64_t SensorImageSeed(int image) { return static_cast<uint64_t>(image) + 1; }

/// One processed image.
struct ImageResult {
  int image{0};                       ///< Index in session.images.
  cv::Mat pixels;                     ///< What the extractor saw (kept with keep_pixels).
  image_proc::StripeProfile profile;  ///< One sample per column.
  std::vector<std::vector<cloud::TruthCrossing>> truth;  ///< With ground truth.
  /// With ground truth and a workpiece that reflects: the ghosts expected per column.
  std::vector<std::vector<cloud::GhostCrossing>> ghosts;
  cloud::StripeComparison comparison;  ///< Profile against truth.
  cloud::PointCloud points;            ///< Its points (none for a frame without a pose).
  std::vector<double> errors;          ///< Per point against the truth.
  cloud::RejectedPoints rejected;      ///< What the robust reconstruction rejected (with it on).
  cloud::PassedOver passed_over;       ///< Candidates its choice passed over, per column.
  size_t reselected{0};  ///< Columns the other camera chose (cloud/cross_selection.h).
};

/// Reads image `image` of the session, checks it (present, decodable, 16-bit single channel of
/// the sensor's size), applies the sensor model if set, extracts the stripe (with the robust
/// reconstruction: its candidates, checked and selected, the rejected ones triangulated too),
/// triangulates it with the frame's used pose and compares both with the truth. Throws Error
/// naming the image.
ImageResult ProcessImage(const ImageContext& ctx, int image);

/// Processes the images pushed to it on `threads` worker threads and delivers each result, in
/// image order, as ProfileExtracted then PointsAdded events (and PassStarted at a pass's first
/// frame), updating `totals` first. With the robust reconstruction the images of one frame are
/// held until the frame is complete and checked against each other (cloud/two_camera.h); with
/// its free-space check a checked frame is then held until the frames of its pass that judge it
/// (cloud::StreamFrames, at most cloud::kStreamFrames later) are checked too, and judged by them
/// and by the pass before.
class ImageStream {
 public:
  /// Starts the workers. `ctx`, `events` and `totals` must outlive the stream.
  ImageStream(const ImageContext& ctx, ScanEvents* events, ScanTotals* totals, int threads);
  /// Stops the workers (results not yet delivered are dropped).
  ~ImageStream();
  ImageStream(const ImageStream&) = delete;
  ImageStream& operator=(const ImageStream&) = delete;
  /// Queues an image that is ready on disk. Rethrows the first error any image raised.
  void Push(int image);
  /// Waits until every image of the session was pushed, processed and delivered; rethrows the
  /// first error.
  void Finish();

 private:
  void Work();
  void Deliver(ImageResult* result);
  void HoldForFreeSpace(bool last);
  void DeliverImage(ImageResult* result);
  void RethrowIfFailed();

  const ImageContext& ctx_;
  ScanEvents* events_;
  ScanTotals* totals_;
  std::mutex mutex_;
  std::condition_variable work_ready_, progress_;
  std::deque<int> queue_;
  std::map<int, ImageResult> ready_;  ///< Done, waiting for an earlier image.
  int next_to_deliver_{0};
  int delivering_{0};  ///< Threads delivering right now (only one delivers at a time).
  int last_pass_{-1};
  std::vector<ImageResult> frame_;  ///< The current frame's images, held for the two-camera check.
  /// A checked frame held for the free-space check, and the frames that judge it.
  struct HeldFrame {
    std::vector<ImageResult> images;
    cloud::StreamJudges judges;
  };
  bool free_space_{false};                        ///< The free-space check runs in the stream.
  std::deque<HeldFrame> held_;                    ///< Checked frames not yet delivered.
  std::map<uint32_t, cloud::PointCloud> recent_;  ///< Checked frames' points, to judge with.
  std::vector<RigidTransform> X_used_;            ///< Every frame's used pose X_TP.
  std::optional<cloud::StreamFrames> frames_;     ///< The frames' sheets and passes.
  int last_held_{-1};                             ///< The last frame held.
  void JudgeInFreeSpace(HeldFrame* held);
  bool stopping_{false};
  std::exception_ptr error_;
  std::vector<std::thread> workers_;
};

}  // namespace povscan::pipeline
