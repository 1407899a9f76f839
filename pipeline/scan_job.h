#pragma once
// The scan job: config -> poses -> POV-Ray scenes -> images (RenderScan), and images -> stripe
// profiles -> cloud -> ground-truth report (ReconstructScan). Options in, Summary out.
//
// Output folder layout:
//   DIR/scan.yaml        manifest: config path, window of interest, render figures
//   DIR/frames.csv       one row per laser frame: time and the probe's V+ location
//   DIR/scenes/*.pov     one scene per frame and camera, plus workpiece.inc
//   DIR/images/*.png     16-bit linear renders (with .key cache files)
//   DIR/overview/*.png   with --overview N: the fixed third camera's view every N frames
//   DIR/joints.csv, DIR/scan.v2   with `robot:`: the joint trajectory and a V+ listing
//   DIR/cloud.ply        the cloud (ReconstructScan)
//   DIR/report.json      figures and ground-truth errors (ReconstructScan)
//   DIR/outliers.csv     every point further than 0.5 mm from the truth (ReconstructScan)
//   DIR/coverage.png     covered / missed / unscannable surface, top view (ReconstructScan)

#include <filesystem>
#include <optional>
#include <string>

#include "cloud/ground_truth.h"
#include "core/ray_caster.h"
#include "pipeline/json.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// Options that override the scene file or control a run.
struct ScanOptions {
  std::optional<image_proc::ExtractorMethod> extractor;  ///< Overrides `extractor.method`.
  std::optional<int> processes;                          ///< Overrides `render.processes`.
  std::optional<int> max_frames;                         ///< Overrides `scan.max_frames`.
  bool ground_truth{true};                               ///< Compare with the true geometry.
  bool full_frame{false};  ///< Render every sensor row, not just the window of interest.
  bool sync_tcp{false};    ///< Take frame poses from the latching chain over loopback TCP.
  std::optional<sync::LatchMode> latch_mode;  ///< Overrides `sync.controller.mode`.
  std::optional<bool> interpolate;            ///< Overrides `sync.interpolation.interpolate`.
  std::optional<int> threads;                 ///< Overrides `render.threads` (per povray process).
  bool progress{true};                        ///< Progress bar on stderr.
  std::optional<int> overview_every;  ///< Overrides `overview.every`: an overview per N frames.
  bool coverage{true};  ///< With ground_truth: coverage of the scannable surface (coverage.png).
  /// Reconstruct with this calibration file's probe (CalibratedProbe) instead of the true one.
  std::optional<std::filesystem::path> calibration;
};

/// The window of interest and frame-rate figures of a planned scan.
struct SensorWindow {
  double depth_near_mm{0}, depth_far_mm{0};  ///< Depth range the scan can meet.
  std::vector<std::array<int, 2>> rows;      ///< Per camera: first and last row rendered.
  int max_rows{0};                           ///< The widest window, in rows.
  double max_frame_rate_hz{0};               ///< The sensor's rate for that window.
};

/// Computes the window of interest for a scan of `config` from the heights its region holds.
SensorWindow ComputeSensorWindow(const SceneConfig& config, double z_top, double z_low);

/// Highest and lowest surface seen from above inside the scan region (a 1 mm grid of rays down).
/// Throws Error if the region holds no part.
std::array<double, 2> RegionHeights(const SceneConfig& config, const RayCaster& truth);

/// What a scan of `config` over surface heights [z_low, z_top] cannot deliver as configured, one
/// sentence each (empty: nothing): surface beyond the probe's far range at the standoff, or
/// profiles and line samples too far apart for the coverage tolerance. The scan still runs.
std::vector<std::string> ScanNotes(const SceneConfig& config, double z_top, double z_low);

/// `notes` as a JSON array of strings (the reports' "notes").
Json NotesJson(const std::vector<std::string>& notes);

/// The scan path of `config`, optionally at another speed or cut to max_frames.
robot::ScanPlan PlanFor(const SceneConfig& config,
                        const RayCaster& truth,
                        std::optional<double> speed = std::nullopt,
                        std::optional<int> max_frames = std::nullopt);

/// Checks the probe housing and, with `robot:`, the arm along `plan` against the part and the
/// table (margin `robot.clearance_mm`, 5 mm without a robot). Throws Error at the first pose that
/// comes too close.
robot::ClearanceReport CheckScanClearance(const SceneConfig& config,
                                          const robot::ScanPlan& plan,
                                          const robot::ArmPlan* arm);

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

/// Plans the scan of `config`, writes scenes and the manifest into `dir`, renders every image.
RenderSummary RenderScan(const SceneConfig& config,
                         const std::filesystem::path& dir,
                         const ScanOptions& options);

/// Renders a given plan with a given window of interest (the adaptive strategy's passes): the
/// same checks and outputs as RenderScan.
RenderSummary RenderPlan(const SceneConfig& config,
                         robot::ScanPlan plan,
                         const SensorWindow& window,
                         const std::filesystem::path& dir,
                         const ScanOptions& options);

/// The window of interest for depths [near, far] along z_P (clamped to the probe's range).
SensorWindow WindowForDepths(const SceneConfig& config, double depth_near_mm, double depth_far_mm);

/// What reconstruction found.
struct ReconstructSummary {
  int frames{0}, images{0};
  size_t points{0};
  double render_seconds{0}, reconstruct_seconds{0};
  std::string extractor;
  cloud::ErrorStats errors;        ///< Point errors against the truth.
  cloud::StripeComparison stripe;  ///< Stripe-level comparison against the truth.
  std::string poses{"true"};       ///< "true" (planned) or "latched" (--sync tcp).
  int frames_flagged{0};           ///< Frames without a latched pose (not reconstructed).
  std::vector<size_t> points_per_camera;
  std::optional<planner::CoverageResult> coverage;  ///< Of the region's scannable surface.
  /// A few lines for the terminal.
  std::string BriefReport() const;
};

/// The coverage of `cloud` (table frame) over the scan region of `config`; writes `png` if set.
planner::CoverageResult MeasureScanCoverage(const SceneConfig& config,
                                            const RayCaster& truth,
                                            const cloud::PointCloud& cloud,
                                            const std::filesystem::path& png = {});

/// The `coverage` block of a report.
Json CoverageJson(const planner::CoverageResult& result, const planner::CoverageParams& params);

/// The `ground_truth` block of a report: the point errors against the true surface.
Json GroundTruthJson(const cloud::ErrorStats& errors);

/// Reconstructs the cloud from the images in `dir`, writes cloud.ply and report.json.
ReconstructSummary ReconstructScan(const std::filesystem::path& dir, const ScanOptions& options);

}  // namespace povscan::pipeline
