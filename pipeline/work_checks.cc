#include "pipeline/work_checks.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "pipeline/scan_job.h"
#include "planner/adaptive_size.h"
#include "planner/coverage.h"
#include "robot/scan_size.h"

namespace povscan::pipeline {

void CheckRenderSize(const SceneConfig& c, double frames, double overviews) {
  const double cameras = static_cast<double>(c.probe.cameras.size());
  const double renders = frames * cameras + overviews;
  if (WithinLimit(c.scan.budget.limits, WorkKind::kRenders, renders)) return;
  const bool overview_drives =
      WithinLimit(c.scan.budget.limits, WorkKind::kRenders, frames * cameras);
  const std::string key =
      overview_drives
          ? "overview.every"
          : robot::ScanSizeKey(
                c.scan, LineWidthAt(c.probe, c.scan.standoff_mm), c.table, WorkKind::kFrames);
  CheckWork(c.scan.budget, WorkKind::kRenders, renders, key);
}

void CheckCoverageWork(const SceneConfig& c) {
  planner::CheckCoverageSize(c.scan.region_min,
                             c.scan.region_max,
                             c.coverage,
                             static_cast<int>(c.probe.cameras.size()),
                             c.scan.budget);
}

void CheckCompareSize(const SceneConfig& c, const std::vector<robot::ScanParams>& scans) {
  const double width = LineWidthAt(c.probe, c.scan.standoff_mm);
  const double cameras = static_cast<double>(c.probe.cameras.size());
  double renders = 0, largest = -1;
  std::string key;
  for (const robot::ScanParams& s : scans) {
    robot::CheckScanSize(s, width, c.table);
    const double frames = robot::PredictScanSize(s, width, c.table).frames;
    renders += frames * cameras;
    if (frames > largest) {
      largest = frames;
      key = robot::ScanSizeKey(s, width, c.table, WorkKind::kFrames);
    }
  }
  CheckWork(c.scan.budget, WorkKind::kRenders, renders, key);
  CheckCoverageWork(c);
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  planner::CheckAdaptiveSize(
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low, c.coverage.tolerance_mm));
}

}  // namespace povscan::pipeline
