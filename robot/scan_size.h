#pragma once
// The size of a scan plan, predicted from its parameters before any of it is built: passes,
// laser frames, and the poses sampled along the motion (polyline waypoints, and the clearance
// check's transit samples every 20 ms). PlanScan and PlanPasses check these predictions against
// the budget (core/work_limits.h) first, so that a configuration asking for 10^13 frames is refused
// in microseconds with the key that asks for them, instead of exhausting memory.
//
// Raster: every pass has the region's length, so frames are counted per pass from its trapezoidal
// profile exactly as the trigger loop counts them. Spiral: the waypoint count and the path length
// are integrals over the spiral angle (r = k phi; arc length k sqrt(1 + phi^2) dphi), evaluated
// numerically; frames are bounded by the whole move's duration times the frame rate.

#include <optional>
#include <string>
#include <vector>

#include "core/work_limits.h"
#include "robot/rotary_table.h"
#include "robot/scan_path.h"

namespace povscan::robot {

/// How much work a plan is, predicted.
struct PlanSize {
  double passes{0};        ///< Passes (spiral: turns), all table angles.
  double frames{0};        ///< Laser frames of the whole plan (before max_frames cuts it).
  double path_samples{0};  ///< Waypoints plus clearance poses on transits and table turns.
};

/// The clearance check's sampling step along transits and table turns (CheckClearance's default).
constexpr double kClearanceStepS = 0.02;

/// The size of PlanPasses(passes, limits, table).
PlanSize PredictPassesSize(const std::vector<PassSpec>& passes,
                           const MotionLimits& limits,
                           const std::optional<RotaryTable>& table = std::nullopt);

/// The size of PlanScan(params, z_top, line_width_mm, table), for any z_top.
PlanSize PredictScanSize(const ScanParams& params,
                         double line_width_mm,
                         const std::optional<RotaryTable>& table = std::nullopt);

/// Throws Error (one line: the key that drives the size, the predicted count and the limit) if
/// PlanScan's predicted passes, frames or path samples exceed `params.budget`. The key is the
/// one of scan.region, speed, frame_rate, pass_overlap, acceleration, transit_speed,
/// table_angles, table.speed, table.acceleration and probe (the line width) whose reset to its
/// default shrinks the prediction most.
void CheckScanSize(const ScanParams& params,
                   double line_width_mm,
                   const std::optional<RotaryTable>& table = std::nullopt);

/// The key CheckScanSize names for `kind` (passes, frames or path samples).
std::string ScanSizeKey(const ScanParams& params,
                        double line_width_mm,
                        const std::optional<RotaryTable>& table,
                        WorkKind kind);

/// As CheckScanSize for PlanPasses: the keys are the pass speed and frame rate (scan.speed,
/// scan.frame_rate), the motion limits and the table's.
void CheckPassesSize(const std::vector<PassSpec>& passes,
                     const MotionLimits& limits,
                     const std::optional<RotaryTable>& table,
                     const WorkBudget& budget);

}  // namespace povscan::robot
