#pragma once
// Predefined scan paths (raster and spiral) over an XY region at a fixed standoff, sampled at the
// laser's frame rate. Each frame carries the probe pose X_WP at its trigger time.
//
// Probe orientation along a path: z_P points down (-z_W), y_P along the direction of motion (so
// the two cameras lead and trail the sheet), x_P = y_P x z_P across it: the laser line lies
// across the motion.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/probe.h"
#include "core/yaml_reader.h"

namespace povscan::robot {

/// The `scan:` block of a scene file.
struct ScanParams {
  std::string pattern{"raster"};         ///< raster | spiral.
  Eigen::Vector2d region_min{-50, -50};  ///< XY area to cover, mm (required in YAML).
  Eigen::Vector2d region_max{50, 50};
  double standoff_mm{150};          ///< From the laser origin to the highest point of the region.
  double speed_mm_s{50};            ///< Along a pass.
  double frame_rate_hz{100};        ///< Laser frames per second.
  double pass_overlap{0.2};         ///< Fraction of the line width shared by neighbouring passes.
  std::string pass_direction{"y"};  ///< Raster only: passes run along x or y.
  int max_frames{0};                ///< If > 0, keep only the first max_frames frames (quick runs).
};

/// Loads `scan:` (unknown keys are errors).
ScanParams LoadScanParams(const YamlNode& node);

/// One laser frame: its trigger time and the probe pose then.
struct ScanFrame {
  int index{0};         ///< 0-based frame number.
  double time_s{0};     ///< Trigger time from the start of the scan.
  int pass{0};          ///< Which pass (raster) or turn (spiral) it belongs to.
  RigidTransform X_WP;  ///< Probe pose in the world at the trigger.
};

/// One straight piece of the path, traversed at constant speed.
struct PathSegment {
  double t0{0}, t1{0};            ///< Start and end time, s.
  RigidTransform X_start, X_end;  ///< Probe poses at t0 and t1 (orientation SLERPs between them).
  bool capture{false};            ///< Frames are triggered along it.
};

/// A sampled scan path.
struct ScanPlan {
  std::vector<PathSegment> segments;  ///< The continuous path, in time order.
  std::vector<ScanFrame> frames;      ///< In trigger order.
  int passes{0};                      ///< Raster passes or spiral turns.
  double line_width_mm{0};            ///< Scan-line width at the standoff.
  double pass_spacing_mm{0};          ///< Lateral spacing of neighbouring passes.
  double probe_z_mm{0};               ///< Height of the laser origin.
  double path_length_mm{0};           ///< Length travelled, transitions included.
  double scan_time_s{0};              ///< Time of the whole path at `speed`.
};

/// Plans the path. `z_top` is the highest surface point in the region; `line_width_mm` the line's
/// width at the standoff (from the probe's field of view).
ScanPlan PlanScan(const ScanParams& params, double z_top, double line_width_mm);

/// The probe pose at time t along the plan's path (clamped to its start and end): the trajectory
/// the controller follows.
RigidTransform PoseAt(const ScanPlan& plan, double t);

/// The probe pose at XY `p` moving along unit XY direction `motion`, laser origin at height z.
RigidTransform ProbePoseAlong(const Eigen::Vector2d& p, const Eigen::Vector2d& motion, double z);

}  // namespace povscan::robot
