#pragma once
// The typed scan session: what a scan folder holds about how it was made. It is built when the
// scan is planned, written as DIR/session.json (through nlohmann-json) before anything renders
// and again when rendering ends, and read back into the same struct by ReadSession: that one
// reader is how `povscan reconstruct DIR` (and every later tool) learns about a folder.
//
// The session keeps, after Ceres's Solver::Summary, what was asked for ("given": the scene file
// and the command line) against what the scan really uses ("used"), with the reason where they
// differ. It holds the frames (their poses as V+ locations, exactly as frames.csv gives them),
// the window of interest, one entry per rendered image, the render figures, the arm and clearance
// figures and, with --sync tcp, the latched pose of every frame.

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "image_proc/stripe_extractor.h"
#include "planner/scan_setup.h"
#include "robot/arm_plan.h"
#include "scene_gen/provenance.h"
#include "scene_gen/shard.h"
#include "sync/controller_sim.h"

namespace povscan::robot {
/// The JSON of a clearance report, as session.json and the reports write it.
void to_json(nlohmann::ordered_json& j, const ClearanceReport& clearance);
}  // namespace povscan::robot

namespace povscan::pipeline {

using planner::SensorWindow;

/// Where a scan's frame poses come from.
enum class PoseSource {
  kPlanned,  ///< The planned (true) trajectory.
  kLatched,  ///< The LOC/FIN chain on loopback (--sync tcp): what the latching server received.
};
/// Names: planned, latched.
const EnumNames<PoseSource>& PoseSourceNames();

/// One setting as asked for and as used (Ceres's *_given / *_used).
struct SettingUse {
  std::string key;    ///< "max_frames", "sync", "extractor", ...
  std::string given;  ///< As asked for: the command line, else the scene file ("" = default).
  std::string used;   ///< What the scan uses.
  std::string note;   ///< Why they differ; empty when they do not.
};

/// The settings a scan's stages really use.
struct UsedSettings {
  image_proc::ExtractorMethod extractor{image_proc::ExtractorMethod::kGaussian3};
  std::string extractor_plugin;            ///< With extractor kPlugin: its library (absolute path).
  int max_frames{0};                       ///< 0: every planned frame.
  PoseSource poses{PoseSource::kPlanned};  ///< Which poses triangulate the cloud.
  bool full_frame{false};                  ///< Every sensor row rendered.
  bool ground_truth{true};                 ///< Compared with the true geometry.
  bool robust{true};      ///< The robust reconstruction (quality checks, selection, two cameras).
  bool coverage{true};    ///< Coverage of the scannable surface measured.
  int overview_every{0};  ///< An overview picture per N frames (0: none).
  /// The calibration file whose estimated probe triangulates the cloud (absolute; empty: the
  /// true probe the images were rendered with).
  std::filesystem::path calibration;
};

/// One laser frame.
struct SessionFrame {
  int index{0};              ///< 0-based.
  double time_s{0};          ///< Trigger time from the start of the scan.
  int pass{0};               ///< Pass (raster) or turn (spiral).
  double table_deg{0};       ///< Rotary-table angle.
  VPlusLocation location_T;  ///< The probe relative to the part (table frame T).
  VPlusLocation location_W;  ///< The probe in the world (what the robot holds).
  /// X_TP: the pose images and the cloud use (from the V+ location, as frames.csv has it).
  RigidTransform X_TP() const { return ToTransform(location_T); }
};

/// One camera image of one frame.
struct SessionImage {
  int frame{0};       ///< Frame index.
  int camera{0};      ///< Camera index in the probe.
  std::string file;   ///< The 16-bit linear render, relative to the scan folder.
  std::string scene;  ///< Its POV-Ray scene, relative to the scan folder.
  int first_row{0};   ///< Rows rendered: [first_row, last_row].
  int last_row{0};
};

/// What rendering did.
struct RenderFigures {
  double wall_s{0};        ///< Wall time of the render stage.
  int rendered{0};         ///< Images povray rendered this time.
  int reused{0};           ///< Images whose cache key matched.
  int processes{0};        ///< povray processes at once.
  double cpu_s{0};         ///< CPU time of all povray processes.
  double utilisation{0};   ///< Fraction of a povray process's wall time spent on a CPU.
  double floor_s{0};       ///< POV-Ray's parse + trace CPU-seconds over the cores (its floor).
  int overview_images{0};  ///< Pictures written to DIR/overview.
};

/// The arm's figures, with a `robot:` block.
struct ArmFigures {
  std::string model;               ///< viper_s650, ...
  std::string branch;              ///< The first pass's IK branch.
  double min_wrist_margin_deg{0};  ///< Closest approach to the wrist singularity.
  double min_limit_margin_deg{0};  ///< Closest approach to a joint limit.
};

/// One frame's latched pose (--sync tcp).
struct LatchedFrame {
  bool ok{false};            ///< A pose could be interpolated for the trigger.
  std::string flag;          ///< Why not, when !ok.
  VPlusLocation location_T;  ///< The latched probe pose relative to the part.
  /// The latched X_TP.
  RigidTransform X_TP() const { return ToTransform(location_T); }
};

/// The latching session's figures (--sync tcp).
struct SyncFigures {
  sync::LatchMode mode{sync::LatchMode::kInterrupt};  ///< How pulses were detected.
  bool interpolate{true};  ///< Poses interpolated along the latched track.
  size_t triggers{0}, latched{0}, overflows{0}, packets{0}, gaps{0};  ///< Counters.
  bool fin{false};                                                    ///< The FIN packet arrived.
  int frames_flagged{0};             ///< Frames without a usable pose.
  std::vector<LatchedFrame> frames;  ///< One per frame.
  std::string report;                ///< The server's text summary.
};

/// A whole scan folder's description.
struct ScanSession {
  static constexpr int kSchemaVersion = 1;  ///< Of session.json.
  std::string status{"planned"};            ///< "planned" before rendering, "rendered" after.
  std::filesystem::path config;             ///< The scene file (absolute).
  /// Every file the scene was loaded from (scene, probe, meshes) with the hash of its content, so
  /// that a folder is never reconstructed against a changed scene.
  std::vector<std::pair<std::filesystem::path, std::string>> inputs;
  std::vector<SettingUse> settings;  ///< Given against used.
  UsedSettings used;                 ///< The settings in effect.
  SensorWindow window;               ///< The window of interest.
  double frame_rate_hz{0};           ///< The highest trigger rate of the plan.
  int passes{0};                     ///< Passes (or spiral turns).
  double path_length_mm{0}, scan_time_s{0}, line_width_mm{0};  ///< Of the plan.
  std::vector<SessionFrame> frames;                            ///< In trigger order.
  std::vector<SessionImage> images;                            ///< Frame-major, camera-minor.
  /// With `render --shard K/N`: this folder holds only shard K's images (frames f with
  /// f mod N = K); `frames` is still the whole scan. Merged by `reconstruct SHARDS... -o DIR`.
  std::optional<scene_gen::ShardSpec> shard;
  /// What rendered the images (POV-Ray version, templates' hash, render settings without the
  /// rows); each image's own record is its `.key` file. Set when rendering ends.
  std::optional<scene_gen::ImageProvenance> provenance;
  RenderFigures render;              ///< Filled when rendering ends.
  std::optional<ArmFigures> robot;   ///< With a `robot:` block.
  robot::ClearanceReport clearance;  ///< Closest approach along the path.
  bool arm_checked{false};           ///< The arm (not only the probe) was checked.
  std::optional<SyncFigures> sync;   ///< With --sync tcp.
  std::vector<std::string> notes;    ///< What the configuration cannot deliver.

  /// The frame poses the cloud is built with: planned, or latched with --sync tcp.
  RigidTransform UsedPose(int frame) const;
  /// False for a frame without a usable latched pose.
  bool Usable(int frame) const;
  /// True when frame `frame`'s images belong in this folder (always, unless it is a shard).
  bool HoldsFrame(int frame) const { return !shard || shard->Owns(frame); }
};

/// The JSON of the arm's figures, as session.json and the reports write them.
void to_json(nlohmann::ordered_json& j, const ArmFigures& arm);

/// The path of the session file in a scan folder.
std::filesystem::path SessionFile(const std::filesystem::path& dir);

/// Writes `session` as DIR/session.json (atomically: a temporary file renamed).
void WriteSession(const ScanSession& session, const std::filesystem::path& dir);

/// Reads DIR/session.json. Throws Error naming the file and the field for a missing folder, a
/// session of another schema version, or a field of the wrong type.
ScanSession ReadSession(const std::filesystem::path& dir);

/// The first part of the plan ("config", "inputs", "used", "window", "plan", "frames", "robot",
/// "clearance", "sync", "notes") in which `a` and `b` differ, or "" when they describe the same
/// scan (images, shard, render figures and settings are not compared).
std::string PlanDifference(const ScanSession& a, const ScanSession& b);

/// Throws Error naming the first of `session.inputs` whose content changed since the scan.
void CheckInputsUnchanged(const ScanSession& session);

}  // namespace povscan::pipeline
