#include "planner/scan_setup.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::planner {

using Eigen::Vector2d;
using Eigen::Vector3d;

SensorWindow WindowForHeights(const Probe& probe, double standoff_mm, double z_top, double z_low) {
  const double z_probe = z_top + standoff_mm;
  return WindowForDepths(probe, standoff_mm - 1.0, z_probe - z_low + 1.0);
}

std::array<double, 2> RegionHeights(const RayCaster& truth,
                                    const Eigen::AlignedBox3d& bounds,
                                    const Vector2d& region_min,
                                    const Vector2d& region_max,
                                    const std::string& source,
                                    const WorkBudget& budget) {
  const Vector2d ext = region_max - region_min;
  const double step = std::min(1.0, std::min(ext.x(), ext.y()) / 100);
  const double nx = std::floor((ext.x() + 1e-9) / step) + 1;
  const double ny = std::floor((ext.y() + 1e-9) / step) + 1;
  CheckWork(budget, WorkKind::kGridCells, nx * ny, "scan.region");
  double top = -1e300, low = 1e300;
  // Counted too (one spare): a step too small to change a large coordinate cannot stall it.
  double i = 0, j = 0;
  for (double x = region_min.x(); x <= region_max.x() + 1e-9 && i <= nx; x += step, ++i, j = 0) {
    for (double y = region_min.y(); y <= region_max.y() + 1e-9 && j <= ny; y += step, ++j) {
      const auto hit = truth.Cast(Vector3d(x, y, bounds.max().z() + 10), Vector3d(0, 0, -1));
      if (!hit) continue;
      top = std::max(top, hit->p_W.z());
      low = std::min(low, hit->p_W.z());
    }
  }
  POVSCAN_THROW_UNLESS(top > -1e300,
                       source,
                       "the region [",
                       region_min.transpose(),
                       "] - [",
                       region_max.transpose(),
                       "] contains no part of the workpiece");
  return {top, low};
}

std::vector<std::string> ScanNotes(const Probe& probe,
                                   const robot::ScanParams& scan,
                                   const AdaptiveParams& adaptive,
                                   const CoverageParams& coverage,
                                   double z_top,
                                   double z_low) {
  std::vector<std::string> notes;
  const double z_probe = z_top + scan.standoff_mm;
  if (z_probe - z_low > probe.far_mm)
    notes.push_back(Str("the region's surface spans z ",
                        z_low,
                        " to ",
                        z_top,
                        " mm, but at standoff ",
                        scan.standoff_mm,
                        " mm the probe's range ends at z ",
                        z_probe - probe.far_mm,
                        " mm: lower surface is not measured"));
  // A surface sample in the middle of a cell of profiles dx apart and line samples dy apart is
  // sqrt((dx/2)^2 + (dy/2)^2) from the nearest point.
  double speed = scan.speed_mm_s, rate = scan.frame_rate_hz;
  if (scan.pattern == robot::ScanPattern::kAdaptive) {  // stage 2's full-resolution passes
    const auto params = MakeContext(probe, scan, adaptive, z_top, z_low).params;
    speed = params.stage2_speed_mm_s;
    rate = params.stage2_frame_rate_hz;
  }
  double dx = speed / rate;
  const double depth = std::min(z_probe - z_low, probe.far_mm);
  const double dy = LineStepAt(probe, depth);
  // Stage-2 passes with their own windows hold the spacing the tolerance needs (pass_window.h).
  const double held = ToleranceSpacing(coverage.tolerance_mm, dy);
  if (scan.pattern == robot::ScanPattern::kAdaptive &&
      adaptive.pass_timing == PassTiming::kWindow && held > 0)
    dx = std::min(dx, held);
  const double gap = std::hypot(dx / 2, dy / 2);
  auto r2 = [](double v) { return std::round(v * 100) / 100; };  // for the text
  if (gap > coverage.tolerance_mm)
    notes.push_back(Str("profiles ",
                        dx,
                        " mm apart (",
                        speed,
                        " mm/s at ",
                        rate,
                        " Hz) and line samples ",
                        r2(dy),
                        " mm apart leave surface up to ",
                        r2(gap),
                        " mm from the nearest point, more than the coverage tolerance (",
                        coverage.tolerance_mm,
                        " mm): coverage will be low; slow the scan, raise its frame rate or set "
                        "coverage.tolerance_mm"));
  return notes;
}

}  // namespace povscan::planner
