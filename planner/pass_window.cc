#include "planner/pass_window.h"

#include <algorithm>
#include <cmath>

namespace povscan::planner {

SensorWindow WindowForDepths(const Probe& probe, double depth_near, double depth_far) {
  SensorWindow w;
  w.depth_near_mm = std::clamp(depth_near, probe.near_mm, probe.far_mm);
  w.depth_far_mm = std::clamp(depth_far, probe.near_mm, probe.far_mm);
  if (w.depth_far_mm < w.depth_near_mm) w.depth_far_mm = w.depth_near_mm;
  for (size_t k = 0; k < probe.cameras.size(); ++k) {
    const auto rows =
        probe.RowWindow(static_cast<int>(k), w.depth_near_mm, w.depth_far_mm, kWindowMarginPx);
    w.rows.push_back(rows);
    w.max_rows = std::max(w.max_rows, rows[1] - rows[0] + 1);
  }
  w.max_frame_rate_hz = probe.timing.MaxFrameRate(w.max_rows);
  return w;
}

double LineStepAt(const Probe& probe, double depth_mm) {
  return LineWidthAt(probe, depth_mm) / probe.cameras.at(0).width;
}

double ToleranceSpacing(double tolerance_mm, double line_step_mm) {
  const double half = 0.5 * line_step_mm;
  return half < tolerance_mm ? 2 * std::sqrt(tolerance_mm * tolerance_mm - half * half) : 0;
}

PassWindow FitPassWindow(const PlanningContext& ctx,
                         double depth_near,
                         double depth_far,
                         robot::PassSpec* pass) {
  const Probe& probe = *ctx.probe;
  PassWindow out;
  out.window = WindowForDepths(probe, depth_near, depth_far);
  out.tolerance_spacing_mm =
      ToleranceSpacing(ctx.tolerance_mm, LineStepAt(probe, out.window.depth_far_mm));
  double spacing = pass->speed_mm_s / pass->frame_rate_hz;  // as planned
  double rate = std::min(pass->frame_rate_hz, out.window.max_frame_rate_hz);
  if (pass->stage == 2 && ctx.params.pass_timing == PassTiming::kWindow) {
    if (out.tolerance_spacing_mm > 0) spacing = std::min(spacing, out.tolerance_spacing_mm);
    rate = out.window.max_frame_rate_hz;
  }
  pass->frame_rate_hz = rate;
  pass->speed_mm_s = spacing * rate;
  out.frame_rate_hz = rate;
  out.speed_mm_s = pass->speed_mm_s;
  out.spacing_mm = spacing;
  return out;
}

PassWindow FitPassWindow(const PlanningContext& ctx,
                         const Prediction& pred,
                         robot::PassSpec* pass) {
  const double margin = ctx.params.window_margin_mm;
  if (pred.depth_max < pred.depth_min)
    return FitPassWindow(ctx, ctx.probe->near_mm, ctx.probe->far_mm, pass);
  return FitPassWindow(ctx, pred.depth_min - margin, pred.depth_max + margin, pass);
}

}  // namespace povscan::planner
