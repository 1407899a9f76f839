// Each adaptive pass's own window of interest, frame rate and speed (planner/pass_window.h): a
// pass over a flat plate fits the narrow band of rows the sensor reads at its top rate, a pass
// over a deep pocket needs more rows and runs slower, and the spacing between profiles is held.

#include "planner/pass_window.h"

#include <gmock/gmock.h>

#include "tests/test_utilities/paper_probe.h"

namespace povscan::planner {
namespace {

robot::ScanParams Scan() {
  robot::ScanParams s;
  s.region_min = {-30, -30};
  s.region_max = {30, 30};
  s.standoff_mm = 140;
  s.speed_mm_s = 50;
  s.frame_rate_hz = 100;  // 0.5 mm between profiles, as planned
  return s;
}

// The window FitPassWindow gives a stage-2 pass over `part` at the scan's standoff.
PassWindow FitOver(const Workpiece& part, double z_top, double z_low, robot::PassSpec* pass) {
  static const Probe probe = test::PaperProbe();
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, z_top, z_low);
  *pass = AimedPass(ctx, 0, 140, 0, true, 50, 100, 2);
  return FitPassWindow(ctx, PredictPass(RayCaster(part), ctx, *pass), pass);
}

TEST(PassWindowTest, AFlatPassRunsAtTheSensorsTopRate) {
  Workpiece plate;
  plate.parts.push_back(BoxSolid{{-60, -60, 0}, {60, 60, 10}});
  robot::PassSpec pass;
  const PassWindow w = FitOver(plate, 10, 10, &pass);
  const Probe probe = test::PaperProbe();
  EXPECT_LE(w.window.max_rows, 128);  // 128 rows: 150 fps (core/probe.h SensorTiming)
  EXPECT_DOUBLE_EQ(w.frame_rate_hz, probe.timing.max_fps);
  EXPECT_DOUBLE_EQ(pass.frame_rate_hz, probe.timing.max_fps);
  // The planned 0.5 mm is within the tolerance's spacing (0.57 mm at 0.3 mm), so it is held.
  EXPECT_GT(w.tolerance_spacing_mm, 0.5);
  EXPECT_NEAR(w.spacing_mm, 0.5, 1e-12);
  EXPECT_NEAR(pass.speed_mm_s, 0.5 * probe.timing.max_fps, 1e-9);
  EXPECT_NEAR(pass.speed_mm_s / pass.frame_rate_hz, w.spacing_mm, 1e-12);
}

TEST(PassWindowTest, APassOverADeepPocketRunsSlowerAtTheSameSpacing) {
  // A pocket 70 mm deep across the whole line: its floor is 210 mm from the laser.
  Workpiece pocket;
  pocket.parts.push_back(BoxSolid{{-60, -60, 0}, {60, 60, 10}});
  pocket.parts.push_back(BoxSolid{{-60, -60, 10}, {-10, 60, 80}});
  pocket.parts.push_back(BoxSolid{{10, -60, 10}, {60, 60, 80}});
  robot::PassSpec flat, deep;
  Workpiece plate;
  plate.parts.push_back(BoxSolid{{-60, -60, 0}, {60, 60, 80}});
  const PassWindow wf = FitOver(plate, 80, 80, &flat);
  const PassWindow wd = FitOver(pocket, 80, 10, &deep);
  EXPECT_GT(wd.window.depth_far_mm, 200);
  EXPECT_GT(wd.window.max_rows, 128);
  EXPECT_LT(wd.frame_rate_hz, wf.frame_rate_hz);
  EXPECT_LT(deep.speed_mm_s, flat.speed_mm_s);
  EXPECT_DOUBLE_EQ(wd.frame_rate_hz, wd.window.max_frame_rate_hz);  // the window's highest
  for (const PassWindow* w : {&wf, &wd}) {
    EXPECT_LE(w->spacing_mm, 0.5 + 1e-12);
    EXPECT_LE(w->spacing_mm, w->tolerance_spacing_mm);
  }
  EXPECT_NEAR(deep.speed_mm_s / deep.frame_rate_hz, 0.5, 1e-12);
}

TEST(PassWindowTest, TheToleranceBoundsTheSpacing) {
  // dx = 2 sqrt(tol^2 - (dy/2)^2): a sample in the middle of a cell of profiles dx apart and line
  // samples dy apart is exactly tol from the nearest point.
  EXPECT_NEAR(ToleranceSpacing(0.3, 0.0), 0.6, 1e-12);
  EXPECT_NEAR(std::hypot(ToleranceSpacing(0.3, 0.17) / 2, 0.17 / 2), 0.3, 1e-12);
  EXPECT_EQ(ToleranceSpacing(0.3, 0.6), 0);
  // Planned profiles 2 mm apart with a 0.3 mm tolerance: the pass is slowed to the tolerance's.
  const Probe probe = test::PaperProbe();
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 10, 10, 0.3);
  robot::PassSpec p = AimedPass(ctx, 0, 140, 0, true, 200, 100, 2);
  const PassWindow w = FitPassWindow(ctx, 139, 141, &p);
  EXPECT_NEAR(w.spacing_mm, w.tolerance_spacing_mm, 1e-12);
  EXPECT_NEAR(p.speed_mm_s / p.frame_rate_hz, w.tolerance_spacing_mm, 1e-12);
  EXPECT_NEAR(w.tolerance_spacing_mm,
              ToleranceSpacing(0.3, LineStepAt(probe, w.window.depth_far_mm)),
              1e-12);
}

TEST(PassWindowTest, StageOneAndFixedTimingKeepThePlannedRate) {
  const Probe probe = test::PaperProbe();
  AdaptiveParams fixed;
  fixed.pass_timing = PassTiming::kFixed;
  for (const auto& [params, stage] : {std::pair{AdaptiveParams{}, 1}, std::pair{fixed, 2}}) {
    const PlanningContext ctx = MakeContext(probe, Scan(), params, 10, 10);
    robot::PassSpec p = AimedPass(ctx, 0, 140, 0, true, 150, 50, stage);
    FitPassWindow(ctx, 139, 141, &p);  // a narrow window: 150 fps possible
    EXPECT_DOUBLE_EQ(p.frame_rate_hz, 50);
    EXPECT_DOUBLE_EQ(p.speed_mm_s, 150);
    p.frame_rate_hz = 100;
    p.speed_mm_s = 50;
    const PassWindow w = FitPassWindow(ctx, probe.near_mm, probe.far_mm, &p);  // all 640 rows
    EXPECT_NEAR(p.frame_rate_hz, w.window.max_frame_rate_hz, 1e-9);            // 50 fps
    EXPECT_NEAR(p.speed_mm_s / p.frame_rate_hz, 0.5, 1e-12);                   // same spacing
  }
}

TEST(PassWindowTest, Stage2PlansOverAFlatPlateAtTheTopRate) {
  Workpiece plate;
  plate.parts.push_back(BoxSolid{{-60, -60, 0}, {60, 60, 10}});
  const Probe probe = test::PaperProbe();
  AdaptiveParams params;
  params.standoffs = {140};
  params.max_tilt_deg = 0;
  const PlanningContext ctx = MakeContext(probe, Scan(), params, 10, 10);
  auto accept = [](const robot::PassSpec&) { return std::string(); };
  const CoverPlan plan = PlanStage2(RayCaster(plate), ctx, accept);
  ASSERT_FALSE(plan.passes.empty());
  for (const auto& p : plan.passes) {
    EXPECT_DOUBLE_EQ(p.frame_rate_hz, probe.timing.max_fps);
    EXPECT_NEAR(p.speed_mm_s / p.frame_rate_hz, 0.5, 1e-12);
  }
}

}  // namespace
}  // namespace povscan::planner
