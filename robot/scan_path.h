#pragma once
// Scan trajectories: raster (boustrophedon), spiral, or any list of straight passes (the adaptive
// planner's), each traversed with a trapezoidal speed profile (acceleration limits), and laser
// frames triggered at the frame rate with the probe pose sampled at each trigger.
//
// Probe orientation along a pass: z_P points down (-z_W), y_P along the direction of motion (so
// the two cameras lead and trail the sheet), x_P = y_P x z_P across it: the laser line lies
// across the motion. A pass may tilt the probe about y_P (the sheet's normal), which turns the
// field-of-view trapezoid within the laser plane.
//
// With a rotary table the path is a sequence of table angles; the table turns only between
// passes, so every pass (and every frame) has one table angle.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/probe.h"
#include "core/work_limits.h"
#include "core/yaml_reader.h"
#include "robot/rotary_table.h"

namespace povscan::robot {

/// How the probe sweeps the region.
enum class ScanPattern {
  kRaster,    ///< Parallel passes, boustrophedon.
  kSpiral,    ///< One inward rectangular spiral.
  kAdaptive,  ///< The paper's two-stage strategy (planner/adaptive.h).
};
/// Names in scene files and on the command line: raster, spiral, adaptive.
const EnumNames<ScanPattern>& ScanPatternNames();

/// A world axis in the XY plane: the direction raster passes run along.
enum class PassAxis { kX, kY };
/// Names: x, y.
const EnumNames<PassAxis>& PassAxisNames();
/// 0 for x, 1 for y: the index of the axis in a vector.
inline int AxisIndex(PassAxis axis) { return axis == PassAxis::kY ? 1 : 0; }
/// The other axis of the plane.
inline PassAxis OtherAxis(PassAxis axis) {
  return axis == PassAxis::kY ? PassAxis::kX : PassAxis::kY;
}

/// The `scan:` block of a scene file.
struct ScanParams {
  ScanPattern pattern{ScanPattern::kRaster};  ///< raster | spiral | adaptive (planner/).
  Eigen::Vector2d region_min{-50, -50};       ///< XY area to cover in the world, mm (required).
  Eigen::Vector2d region_max{50, 50};
  double standoff_mm{150};          ///< From the laser origin to the highest point of the region.
  double speed_mm_s{50};            ///< Along a pass.
  double transit_speed_mm_s{0};     ///< Between passes; 0: the pass speed.
  double acceleration_mm_s2{1000};  ///< Every move starts and ends at rest; 0: no limit.
  double frame_rate_hz{100};        ///< Laser frames per second.
  double pass_overlap{0.2};         ///< Fraction of the line width shared by neighbouring passes.
  PassAxis pass_direction{PassAxis::kY};  ///< Raster only: passes run along x or y.
  /// false: a pass run the other way keeps the probe's heading and travels backwards (the two
  /// cameras mirror each other about the laser sheet); true: the probe turns round to face it.
  bool turn_round{false};
  std::vector<double> table_angles{0};  ///< With a table: the pattern is repeated at each angle.
  int max_frames{0};  ///< If > 0, plan only the first max_frames frames (quick runs).
  /// Not from the `scan:` block: the work limits the plan is checked against (a command-line
  /// flag raises them) and where the scene file's keys came from, for the refusal's message.
  WorkBudget budget;
};

/// Loads `scan:` (unknown keys are errors).
ScanParams LoadScanParams(const YamlNode& node);

/// How the probe moves: speeds and limits shared by every move of a plan.
struct MotionLimits {
  double transit_speed_mm_s{50};     ///< Between passes.
  double acceleration_mm_s2{1000};   ///< 0: no limit.
  double rotation_speed_deg_s{360};  ///< The probe turns no faster than this.
  double table_speed_deg_s{45};      ///< Rotary table.
  double table_acceleration_deg_s2{90};
};

/// The limits a ScanParams (and table) implies.
MotionLimits LimitsOf(const ScanParams& params, const std::optional<RotaryTable>& table);

/// How long a rest-to-rest transit from probe pose `from` to `to` takes: a trapezoid over the
/// longer of the distance and the turn (the probe turns no faster than the rotation limit).
double TransitDuration(const RigidTransform& from,
                       const RigidTransform& to,
                       const MotionLimits& limits);

/// Rest-to-rest trapezoidal speed profile over a distance: accelerate at `a`, cruise at `v`,
/// brake at `a` (a triangle when the distance is too short to reach v). a = 0: no limit.
struct Trapezoid {
  double length{0};  ///< Distance (mm, or degrees for the table).
  double v{1};       ///< Cruise speed.
  double a{0};       ///< Acceleration; 0 is unlimited.
  /// Time to cover `length`.
  double Duration() const;
  /// Distance covered after time t (clamped to [0, Duration()]).
  double DistanceAt(double t) const;
};

/// One straight pass of the probe: laser origin from `a` to `b` (XY) at height z.
struct PassSpec {
  Eigen::Vector2d a{0, 0}, b{0, 1};  ///< Start and end of the laser origin, world XY, mm.
  double z_mm{150};                  ///< Height of the laser origin.
  double tilt_deg{0};                ///< Probe rotation about y_P (the motion direction).
  double table_deg{0};               ///< Table angle during the pass.
  double speed_mm_s{50};             ///< Along the pass.
  double frame_rate_hz{100};         ///< Triggers per second.
  int stage{0};                      ///< Free label (the adaptive planner's stage 1 or 2).
  bool facing_back{false};           ///< y_P points from b to a: the probe travels backwards.
};

/// The probe's heading along a pass (its y_P in XY, unit): from a to b, or back if facing_back.
Eigen::Vector2d Heading(const PassSpec& pass);

/// The same line of sight travelled from b to a: the probe turned round (the tilt about y_P
/// mirrored) if `turn_round`, else the same poses passed backwards.
PassSpec Reversed(const PassSpec& pass, bool turn_round);

/// One laser frame: its trigger time and the probe pose then.
struct ScanFrame {
  int index{0};         ///< 0-based frame number.
  double time_s{0};     ///< Trigger time from the start of the scan.
  int pass{0};          ///< Which pass (raster) or turn (spiral) it belongs to.
  double table_deg{0};  ///< Rotary-table angle at the trigger (0 without a table).
  RigidTransform X_WP;  ///< Probe pose in the world at the trigger (what the robot holds).
  RigidTransform X_TP;  ///< Probe pose in the table frame T: relative to the part. X_WP without
                        ///< a table. Images and the cloud use this one.
};

/// One motion from rest to rest: the probe along a polyline of poses, or the table turning.
struct Move {
  double t0{0}, t1{0};                    ///< Start and end time, s.
  std::vector<RigidTransform> waypoints;  ///< Probe poses X_WP (one for a table turn).
  std::vector<double> s;      ///< Path parameter at each waypoint: distance, or the turn's angle
                              ///< times speed / rotation speed where the turn takes longer.
  std::vector<char> capture;  ///< Per polyline segment: frames are triggered on it.
  std::vector<int> pass;      ///< Per polyline segment: its pass.
  Trapezoid profile;          ///< Over s (or over the table's degrees).
  double table_deg0{0}, table_deg1{0};  ///< Table angle at the start and the end.
  double frame_rate_hz{100};            ///< Triggers per second on capturing segments.
  int stage{0};                         ///< The pass's stage label.
  double length_mm{0};                  ///< Distance the laser origin travels.
};

/// A sampled scan path.
struct ScanPlan {
  std::vector<Move> moves;           ///< The continuous path, in time order.
  std::vector<ScanFrame> frames;     ///< In trigger order.
  std::vector<PassSpec> pass_specs;  ///< The passes (raster and adaptive plans).
  int passes{0};                     ///< Passes or spiral turns.
  double line_width_mm{0};           ///< Scan-line width at the standoff.
  double pass_spacing_mm{0};         ///< Lateral spacing of neighbouring passes.
  double probe_z_mm{0};              ///< Height of the laser origin (raster and spiral).
  double path_length_mm{0};          ///< Length the laser origin travels, transitions included.
  double scan_time_s{0};             ///< Time of the whole path, table turns included.
  std::optional<RotaryTable> table;  ///< The table the angles refer to.
};

/// The raster or spiral of `params`. `z_top` is the highest surface point in the region;
/// `line_width_mm` the line's width at the standoff (from the probe's field of view). Its size is
/// predicted and checked against `params.budget` first (robot/scan_size.h); with max_frames the
/// plan stops at that many frames (the moves after the last of them are not planned).
ScanPlan PlanScan(const ScanParams& params,
                  double z_top,
                  double line_width_mm,
                  const std::optional<RotaryTable>& table = std::nullopt);

/// A plan through straight passes in the given order, joined by transit moves (the probe turns
/// to the next pass's orientation while it moves there; the table turns while the arm waits).
/// Its size is checked against `budget` first; with max_frames > 0 it stops at that many frames.
ScanPlan PlanPasses(const std::vector<PassSpec>& passes,
                    const MotionLimits& limits,
                    const std::optional<RotaryTable>& table = std::nullopt,
                    const WorkBudget& budget = {},
                    int max_frames = 0);

/// The raster passes of `params` at laser height z, one list per table angle in order.
std::vector<PassSpec> RasterPasses(const ScanParams& params, double z, double line_width_mm);

/// The probe pose at time t along the plan's path (clamped to its start and end): the trajectory
/// the controller follows.
RigidTransform PoseAt(const ScanPlan& plan, double t);

/// The table angle at time t.
double TableAt(const ScanPlan& plan, double t);

/// The probe pose at XY `p` moving along unit XY direction `motion`, laser origin at height z,
/// tilted by `tilt_deg` about the motion direction.
RigidTransform ProbePoseAlong(const Eigen::Vector2d& p,
                              const Eigen::Vector2d& motion,
                              double z,
                              double tilt_deg = 0);

/// The probe's pose at the start (a) or the end (b) of a straight pass, facing its Heading.
RigidTransform PassPose(const PassSpec& pass, bool at_end);

/// Keeps the first `max_frames` frames (and the moves up to the last of them); 0 keeps all. (The
/// planners stop at max_frames themselves; this cuts a plan that was built whole.)
void TruncatePlan(int max_frames, ScanPlan* plan);

}  // namespace povscan::robot
