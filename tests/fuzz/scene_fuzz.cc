// libFuzzer target for scene files: YAML text -> LoadSceneConfigText -> planning, with a small
// work budget (core/work_limits.h) so that every input ends quickly in a plan or povscan::Error:
// no crash, no sanitizer report, no other exception, no hang. Relative paths (the probe, meshes)
// resolve against examples/, so the corpus (tests/fuzz/corpus/scene/, seeded from the examples)
// loads the real probe.
//
// Planning covers what `povscan plan` and `povscan render` do before the first render: the
// region's heights, the notes, the window of interest, the coverage measure's size, and then the
// raster or spiral with the arm's joints (and its collision check when the motion is short), or
// the adaptive strategy's size checks and its first stage-1 passes predicted on the exact
// geometry.

#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "pipeline/scan_job.h"
#include "pipeline/work_checks.h"
#include "planner/adaptive_size.h"
#include "planner/scan_setup.h"
#include "robot/scan_size.h"
#include "scene_gen/pov_writer.h"

#ifndef POVSCAN_FUZZ_BASE
#error "POVSCAN_FUZZ_BASE (the folder relative paths resolve against) must be defined"
#endif

namespace {

using namespace povscan;

// A budget small enough that any plan within it takes milliseconds.
WorkLimits FuzzLimits() {
  WorkLimits l;
  l.frames = 2000;
  l.renders = 4000;
  l.passes = 50;
  l.path_samples = 20000;
  l.grid_cells = 20000;
  l.candidates = 500;
  l.cover_cells = 1e7;
  l.ray_casts = 2e6;
  l.extractions = 100;
  return l;
}

void PlanRasterOrSpiral(const pipeline::SceneConfig& c, double z_top) {
  const robot::ScanPlan plan = pipeline::PlanForTop(c, z_top);
  if (plan.frames.empty() || static_cast<double>(plan.frames.size()) > c.scan.budget.limits.frames)
    std::abort();
  const robot::PlanSize size =
      robot::PredictScanSize(c.scan, LineWidthAt(c.probe, c.scan.standoff_mm), c.table);
  if (size.path_samples <= 500) {
    pipeline::VetPlan(c, plan);  // the arm's joints and the collision check of the whole motion
  } else if (c.robot) {
    robot::PlanArm(*c.robot, c.probe.X_FP, plan);
  }
  (void)scene_gen::FrameScene(c.probe, 0, plan.frames[0].X_TP, c.workpiece, "w.inc");
}

void PlanAdaptive(const pipeline::SceneConfig& c,
                  const RayCaster& truth,
                  double z_top,
                  double z_low) {
  const planner::PlanningContext ctx =
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low);
  planner::CheckAdaptiveSize(ctx);
  const planner::PlanningContext c1 = planner::WithPassAxis(ctx, planner::Stage1Axis(ctx));
  std::optional<double> last;
  double prev = 0;
  for (int i = 0; i < 3; ++i) {
    const auto p = planner::Stage1Pass(c1, i, last, prev);
    if (!p) break;
    const planner::Prediction pr = planner::PredictPass(truth, c1, *p);
    last = pr.max_across > -1e300 ? std::optional<double>(pr.max_across) : std::nullopt;
    prev = p->a[1 - planner::AlongAxis(c1)];
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const pipeline::SceneConfig c =
        pipeline::LoadSceneConfigText(std::string(reinterpret_cast<const char*>(data), size),
                                      std::string(POVSCAN_FUZZ_BASE) + "/fuzz_scene.yaml",
                                      FuzzLimits());
    (void)scene_gen::WorkpieceInclude(c.workpiece);
    const RayCaster truth(c.workpiece);
    const auto [z_top, z_low] = pipeline::RegionHeights(c, truth);
    (void)pipeline::ScanNotes(c, z_top, z_low);
    (void)planner::WindowForHeights(c.probe, c.scan.standoff_mm, z_top, z_low);
    pipeline::CheckCoverageWork(c);
    if (c.scan.pattern == robot::ScanPattern::kAdaptive)
      PlanAdaptive(c, truth, z_top, z_low);
    else
      PlanRasterOrSpiral(c, z_top);
  } catch (const Error&) {
  }
  return 0;
}
