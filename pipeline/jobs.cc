#include "pipeline/jobs.h"

#include <iomanip>
#include <sstream>

namespace povscan::pipeline {

std::string RenderBrief(const RenderSummary& r, const std::filesystem::path& dir) {
  std::ostringstream os;
  if (!r.sync_report.empty()) os << r.sync_report << "\n";
  os << r.frames << " frames, " << r.images << " images: " << r.stats.rendered << " rendered, "
     << r.stats.reused << " reused, " << std::fixed << std::setprecision(1) << r.stats.wall_s
     << " s\n";
  os << "min clearance " << std::setprecision(1) << r.clearance.closest.distance_mm << " mm ("
     << r.clearance.closest.body << " to " << r.clearance.closest.obstacle << ", "
     << (r.arm ? "arm and probe" : "probe only") << ", " << r.clearance.poses_checked
     << " poses checked)\n";
  if (r.overview_images > 0)
    os << r.overview_images << " overview pictures in " << (dir / "overview").string() << "\n";
  return os.str();
}

std::string ScanOutcome::BriefReport(const std::filesystem::path& dir) const {
  std::ostringstream os;
  if (scan) os << RenderBrief(scan->render, dir) << scan->reconstruct.BriefReport();
  if (adaptive) os << adaptive->BriefReport();
  os << "wrote " << (dir / "cloud.ply").string() << " and " << (dir / "report.json").string()
     << "\n";
  return os.str();
}

ScanOutcome Scan(const SceneConfig& config,
                 const std::filesystem::path& dir,
                 const ScanOptions& options) {
  ScanOutcome out;
  if (config.scan.pattern == robot::ScanPattern::kAdaptive)
    out.adaptive = RunAdaptiveScan(config, dir, options);
  else
    out.scan = RunScan(config, dir, options);
  return out;
}

}  // namespace povscan::pipeline
