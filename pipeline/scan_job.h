#pragma once
// The scan job: config -> poses -> POV-Ray scenes -> images -> stripe profiles -> cloud -> report,
// as one stream. The scan is planned into a typed ScanSession (pipeline/scan_session.h); every
// image is extracted, triangulated and compared with the truth as soon as povray has rendered it;
// the points go straight to the PLY and the statistics; observers (pipeline/scan_events.h) see it
// all happen. `povscan render` stops after the images, `povscan reconstruct` streams the images
// already in a folder through the same stages. Options in, Summary out.
//
// Output folder layout:
//   DIR/session.json     the typed session: settings given and used, frames, images, figures
//   DIR/frames.csv       one row per laser frame: time and the probe's V+ location (for users)
//   DIR/scenes/*.pov     one scene per frame and camera, plus workpiece.inc
//   DIR/images/*.png     16-bit linear renders (with .key cache files)
//   DIR/overview/*.png   with --overview N: the fixed third camera's view every N frames
//   DIR/joints.csv, DIR/scan.v2   with `robot:`: the joint trajectory and a V+ listing
//   DIR/latched.csv, DIR/frames_latched.csv   with --sync tcp: the latched track, frame poses
//   DIR/cloud.ply        the cloud
//   DIR/report.json      figures and ground-truth errors
//   DIR/outliers.csv     every point further than 0.5 mm from the truth
//   DIR/profiles.csv     every column of every image: extracted row and the truth
//   (cloud/scan_files.h) DIR/point_errors.f32 with the truth: each point's error, float32 in cloud
//   order DIR/report.html      everything above in one page that opens from file:// (report/)
//   DIR/coverage.png     covered / missed / unscannable surface, top view, axes in mm
//   DIR/sensor/*.tif     with a sensor model: the digital images the extractor saw

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/ray_caster.h"
#include "pipeline/scan_events.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// Options that override the scene file or control a run.
struct ScanOptions {
  std::optional<image_proc::ExtractorMethod> extractor;  ///< Overrides `extractor.method`.
  std::string extractor_plugin;   ///< With extractor kPlugin: its library (absolute path).
  std::optional<int> processes;   ///< Overrides `render.processes`.
  std::optional<int> max_frames;  ///< Overrides `scan.max_frames`.
  bool ground_truth{true};        ///< Compare with the true geometry.
  std::optional<bool> robust;     ///< Overrides `robust.enabled` (--robust on|off).
  bool full_frame{false};         ///< Render every sensor row, not just the window of interest.
  bool sync_tcp{false};           ///< Take frame poses from the latching chain over loopback TCP.
  std::optional<sync::LatchMode> latch_mode;  ///< Overrides `sync.controller.mode`.
  std::optional<bool> interpolate;            ///< Overrides `sync.interpolation.interpolate`.
  std::optional<int> threads;                 ///< Overrides `render.threads` (per povray process).
  bool progress{true};                        ///< Progress bar and notes on stderr.
  std::optional<int> overview_every;  ///< Overrides `overview.every`: an overview per N frames.
  bool coverage{true};  ///< With ground_truth: coverage of the scannable surface (coverage.png).
  std::vector<ScanObserver*> observers;  ///< More observers of the scan's events (not owned).
  /// The work limits for a configuration the job loads itself (reconstruct reloads the session's
  /// scene); a scene loaded by the caller carries its own (LoadSceneConfig's, in scan.budget).
  WorkLimits limits;
  bool html_report{true};  ///< Write DIR/report.html at the end (pipeline/html_report.h).
  /// `povscan render --shard K/N`: plan the whole scan, render only shard K's frames.
  std::optional<scene_gen::ShardSpec> shard;
  /// Reconstruct with this calibration file's probe (CalibratedProbe) instead of the true one;
  /// the images are still rendered with the true probe (issue #13).
  std::optional<std::filesystem::path> calibration;
};

/// Highest and lowest surface seen from above inside the scan region of `config`.
std::array<double, 2> RegionHeights(const SceneConfig& config, const RayCaster& truth);

/// What a scan of `config` over surface heights [z_low, z_top] cannot deliver as configured
/// (planner::ScanNotes with the scene's settings).
std::vector<std::string> ScanNotes(const SceneConfig& config, double z_top, double z_low);

/// The window of interest for depths [near, far] along z_P (clamped to the probe's range).
SensorWindow WindowForDepths(const SceneConfig& config, double depth_near_mm, double depth_far_mm);

/// The raster or spiral path of `config`, optionally at another speed or stopped after
/// max_frames frames. Throws Error for an adaptive scene (its passes come from its own data).
robot::ScanPlan PlanFor(const SceneConfig& config,
                        const RayCaster& truth,
                        std::optional<double> speed = std::nullopt,
                        std::optional<int> max_frames = std::nullopt);
/// As above, for a caller that has the region's heights already: `z_top`, RegionHeights()[0],
/// sets the pass height (the grid of rays is not cast again).
robot::ScanPlan PlanForTop(const SceneConfig& config,
                           double z_top,
                           std::optional<double> speed = std::nullopt,
                           std::optional<int> max_frames = std::nullopt);

/// Checks the probe housing and, with `robot:`, the arm along `plan` against the part and the
/// table (margin `robot.clearance_mm`, 5 mm without a robot). Throws Error at the first pose that
/// comes too close; `query` says at which poses the distance is measured.
robot::ClearanceReport CheckScanClearance(
    const SceneConfig& config,
    const robot::ScanPlan& plan,
    const robot::ArmPlan* arm,
    robot::ClearanceQuery query = robot::ClearanceQuery::kEveryPose);

/// A plan that passed the checks before anything renders.
struct VettedPlan {
  std::optional<robot::ArmPlan> arm;  ///< The joints, with `robot:`.
  robot::ClearanceReport clearance;   ///< The closest approach along the path.
};

/// The checks of `plan`: with `robot:` every frame reachable, within the joint limits and away
/// from singularities (robot::PlanArm); then collisions (CheckScanClearance). Throws Error naming
/// the first pose that fails. A caller that needs only the verdict passes
/// ClearanceQuery::kWhereMarginCouldFail (the report's closest approach is then an upper bound on
/// the true one).
VettedPlan VetPlan(const SceneConfig& config,
                   const robot::ScanPlan& plan,
                   robot::ClearanceQuery query = robot::ClearanceQuery::kEveryPose);

/// What rendering did.
struct RenderSummary {
  int frames{0}, images{0};
  int overview_images{0};  ///< Pictures written to DIR/overview.
  scene_gen::RenderStats stats;
  SensorWindow window;
  robot::ScanPlan plan;
  std::string sync_report;            ///< The latching session's summary, with --sync tcp.
  std::optional<robot::ArmPlan> arm;  ///< The joint trajectory, when the scene places a robot.
  robot::ClearanceReport clearance;   ///< The closest approach to the part along the path.
};

/// What reconstruction found.
struct ReconstructSummary {
  int frames{0}, images{0};
  size_t points{0};
  double render_seconds{0}, reconstruct_seconds{0};
  std::string extractor;
  cloud::ErrorStats errors;  ///< Point errors against the truth.
  /// The same over the points off the truth's depth edges (cloud::AtDepthEdges, 1 mm), and how
  /// many points lay at one.
  cloud::ErrorStats off_edges;
  size_t edge_points{0};                   ///< Points at a depth edge, left out of off_edges.
  cloud::StripeComparison stripe;          ///< Stripe-level comparison against the truth.
  PoseSource poses{PoseSource::kPlanned};  ///< Planned, or latched (--sync tcp).
  int frames_flagged{0};                   ///< Frames without a latched pose (not reconstructed).
  std::vector<size_t> points_per_camera;
  std::optional<planner::CoverageResult> coverage;  ///< Of the region's scannable surface.
  /// The robust reconstruction's rejections (when it was on); judged with the truth.
  std::optional<cloud::RejectionStats> rejection;
  std::vector<std::string> notes;  ///< What the configuration cannot deliver; unused settings.
  /// A few lines for the terminal.
  std::string BriefReport() const;
};

/// What a whole scan did.
struct ScanSummary {
  RenderSummary render;
  ReconstructSummary reconstruct;
};

/// Plans the raster or spiral of `config` and renders every image into `dir` (`povscan render`);
/// with options.shard only that shard's images (the session lists the whole plan).
RenderSummary RenderScan(const SceneConfig& config,
                         const std::filesystem::path& dir,
                         const ScanOptions& options);

/// Plans, renders and reconstructs `config` into `dir` as one stream (`povscan scan` of a raster
/// or spiral scene).
ScanSummary RunScan(const SceneConfig& config,
                    const std::filesystem::path& dir,
                    const ScanOptions& options);

/// The same for a given plan and window (the adaptive strategy's passes), named `name` in the
/// events.
ScanSummary RunPlannedScan(const SceneConfig& config,
                           robot::ScanPlan plan,
                           const SensorWindow& window,
                           const std::filesystem::path& dir,
                           const ScanOptions& options,
                           const std::string& name = "scan");

/// Streams the images already in `dir` into the cloud and report (`povscan reconstruct`). Throws
/// Error for a shard folder (pipeline/shard_merge.h merges shards).
ReconstructSummary ReconstructScan(const std::filesystem::path& dir, const ScanOptions& options);

/// The coverage of `cloud` (table frame) over the scan region of `config`; writes `png` if set.
planner::CoverageResult MeasureScanCoverage(const SceneConfig& config,
                                            const RayCaster& truth,
                                            const cloud::PointCloud& cloud,
                                            const std::filesystem::path& png = {});

/// The scannable-surface samples of `config`'s region (planner::SampleScannableSurface).
std::vector<planner::SurfaceSample> CoverageSamples(const SceneConfig& config,
                                                    const RayCaster& truth);

}  // namespace povscan::pipeline
