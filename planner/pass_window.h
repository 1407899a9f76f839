#pragma once
// The window of interest of a pass, the frame rate it allows and the speed that keeps the profile
// spacing (issue #18 s.1). The paper's sensor reads out only a window of interest of its rows:
// the frame time is fixed + rows x per-row time (core/probe.h SensorTiming), so a pass whose
// depth range fits a narrow band of rows can trigger up to the sensor's maximum rate (150 fps for
// the paper's probe, 128 rows). A raster opens its window to the whole part's depth range; an
// adaptive pass knows its own depths from the stage-1 model and can fly faster at the same
// spacing between profiles.

#include <array>
#include <vector>

#include "core/probe.h"
#include "planner/adaptive.h"

namespace povscan::planner {

/// The window of interest and frame-rate figures of a planned scan.
struct SensorWindow {
  double depth_near_mm{0}, depth_far_mm{0};  ///< Depth range the scan can meet, along z_P.
  std::vector<std::array<int, 2>> rows;      ///< Per camera: first and last row rendered.
  int max_rows{0};                           ///< The widest window, in rows.
  double max_frame_rate_hz{0};               ///< The sensor's rate for that window.
};

/// Rows above and below the depth band left for the stripe's flanks.
constexpr double kWindowMarginPx = 12;

/// The window of interest for depths [near, far] along z_P (clamped to the probe's range).
SensorWindow WindowForDepths(const Probe& probe, double depth_near_mm, double depth_far_mm);

/// The distance between neighbouring samples along the laser line at `depth_mm` from O: the line
/// width there over the sensor columns.
double LineStepAt(const Probe& probe, double depth_mm);

/// The widest spacing of profiles that leaves no surface farther than `tolerance_mm` from a point
/// when the samples along the line are `line_step_mm` apart: a point in the middle of a cell is
/// hypot(dx / 2, dy / 2) from its corners, so dx = 2 sqrt(tol^2 - (dy / 2)^2); 0 if none does.
double ToleranceSpacing(double tolerance_mm, double line_step_mm);

/// What a pass flies with: its window, frame rate, speed and profile spacing.
struct PassWindow {
  SensorWindow window;             ///< The rows rendered and read out, the rate they allow.
  double frame_rate_hz{0};         ///< Triggers per second.
  double speed_mm_s{0};            ///< Along the pass.
  double spacing_mm{0};            ///< Between profiles: speed / frame rate.
  double tolerance_spacing_mm{0};  ///< The widest spacing the coverage tolerance allows at the
                                   ///< window's far depth (ToleranceSpacing); 0: none does.
};

/// Fits `pass` to the depths [depth_near, depth_far] along z_P (its window covers them): with
/// `pass_timing: window` a stage-2 pass triggers at the highest rate that window allows and flies
/// at the speed that keeps its planned spacing, or the tolerance spacing where that is smaller.
/// Stage-1 passes (and `pass_timing: fixed`) keep their planned rate and spacing, slowed to the
/// window's rate if it is lower. Writes the rate and speed into `pass`.
PassWindow FitPassWindow(const PlanningContext& ctx,
                         double depth_near_mm,
                         double depth_far_mm,
                         robot::PassSpec* pass);

/// FitPassWindow for the depths `pred` predicts, +- `adaptive.window_margin_mm` (the model's
/// error); the probe's whole range if it predicts none.
PassWindow FitPassWindow(const PlanningContext& ctx, const Prediction& pred, robot::PassSpec* pass);

}  // namespace povscan::planner
