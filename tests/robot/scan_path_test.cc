#include "robot/scan_path.h"

#include <cmath>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::robot {
namespace {

using Eigen::Vector3d;

ScanParams Raster() {
  ScanParams p;
  p.region_min = {-30, -40};
  p.region_max = {60, 40};
  p.standoff_mm = 150;
  p.speed_mm_s = 50;
  p.frame_rate_hz = 100;
  p.pass_overlap = 0.2;
  return p;
}

TEST(ScanPathTest, RasterPassesCoverTheRegionWithOverlap) {
  const ScanPlan plan = PlanScan(Raster(), 50, 55);
  EXPECT_EQ(plan.passes, 2);  // 90 mm wide: 55 + 44 >= 90
  EXPECT_DOUBLE_EQ(plan.pass_spacing_mm, 44);
  EXPECT_DOUBLE_EQ(plan.probe_z_mm, 200);
  // 80 mm at 0.5 mm per frame: 161 frames per pass.
  ASSERT_EQ(plan.frames.size(), 322u);
  EXPECT_NEAR(plan.frames[0].X_WP.translation().x(), 15 - 22, 1e-12);
  EXPECT_NEAR(plan.frames[161].X_WP.translation().x(), 15 + 22, 1e-12);
  EXPECT_NEAR(plan.frames[0].X_WP.translation().y(), -40, 1e-12);
  EXPECT_NEAR(plan.frames[160].X_WP.translation().y(), 40, 1e-9);
  EXPECT_NEAR(plan.frames[161].X_WP.translation().y(), 40, 1e-9);  // boustrophedon
  // Path: two passes of 80 plus a 44 mm transition.
  EXPECT_NEAR(plan.path_length_mm, 204, 1e-9);
  EXPECT_NEAR(plan.scan_time_s, 204 / 50.0, 1e-12);
}

TEST(ScanPathTest, FramesAreAtTheFrameRate) {
  const ScanPlan plan = PlanScan(Raster(), 50, 55);
  for (size_t i = 1; i < 161; ++i)
    EXPECT_NEAR(plan.frames[i].time_s - plan.frames[i - 1].time_s, 0.01, 1e-12);
  // The second pass starts after the transition (44 mm at 50 mm/s).
  EXPECT_NEAR(plan.frames[161].time_s - plan.frames[160].time_s, 44 / 50.0, 1e-9);
}

TEST(ScanPathTest, ProbeLooksDownWithCamerasAlongTheMotion) {
  const ScanPlan plan = PlanScan(Raster(), 50, 55);
  const auto& R0 = plan.frames[10].X_WP.linear();
  EXPECT_TRUE(test::CompareMatrices(R0.col(2), Vector3d(0, 0, -1), 1e-15));  // z_P down
  EXPECT_TRUE(test::CompareMatrices(R0.col(1), Vector3d(0, 1, 0), 1e-15));   // y_P = motion
  EXPECT_NEAR(R0.determinant(), 1, 1e-15);
  const auto& R1 = plan.frames[200].X_WP.linear();  // the return pass moves along -y
  EXPECT_TRUE(test::CompareMatrices(R1.col(1), Vector3d(0, -1, 0), 1e-15));
}

TEST(ScanPathTest, SpiralStaysNearTheRegionAndKeepsSpeed) {
  ScanParams p = Raster();
  p.pattern = "spiral";
  p.region_min = {-40, -40};
  p.region_max = {40, 40};
  const ScanPlan plan = PlanScan(p, 30, 50);
  ASSERT_GT(plan.frames.size(), 100u);
  for (size_t i = 0; i < plan.frames.size(); ++i) {
    const Vector3d t = plan.frames[i].X_WP.translation();
    EXPECT_LE(std::abs(t.x()), 40 + 25 + 1e-9);
    EXPECT_LE(std::abs(t.y()), 40 + 25 + 1e-9);
    EXPECT_NEAR(plan.frames[i].X_WP.linear().col(2).z(), -1, 1e-12);
    if (i > 0 && plan.frames[i].time_s - plan.frames[i - 1].time_s < 0.0101) {
      // Consecutive frames 0.5 mm apart along the arc: the chord is a little shorter.
      const double chord = (t - plan.frames[i - 1].X_WP.translation()).norm();
      EXPECT_NEAR(chord, 0.5, 0.01);
    }
  }
}

TEST(ScanPathTest, YamlErrors) {
  EXPECT_THROW(LoadScanParams(LoadYamlString("standoff: 150")), Error);  // no region
  EXPECT_THROW(LoadScanParams(LoadYamlString("region: {min: [0,0], max: [-1, 5]}\nstandoff: 150")),
               Error);
  EXPECT_THROW(LoadScanParams(LoadYamlString(
                   "region: {min: [0,0], max: [1, 5]}\nstandoff: 150\npattern: zigzag")),
               Error);
  const ScanParams p =
      LoadScanParams(LoadYamlString("region: {min: [0,0], max: [1, 5]}\nstandoff: 120\nspeed: 10"));
  EXPECT_EQ(p.standoff_mm, 120);
  EXPECT_EQ(p.speed_mm_s, 10);
}

}  // namespace
}  // namespace povscan::robot

namespace povscan::robot {
namespace {

TEST(ScanPathPoseAtTest, FramesLieOnTheContinuousPath) {
  ScanParams p;
  p.region_min = {-30, -40};
  p.region_max = {60, 40};
  const ScanPlan plan = PlanScan(p, 50, 55);
  for (const auto& f : plan.frames)
    EXPECT_TRUE(test::CompareMatrices(PoseAt(plan, f.time_s).matrix(), f.X_WP.matrix(), 1e-9))
        << "frame " << f.index;
  // Mid-transition the probe is half-way across and half-way turned (yaw 90 of 180 degrees).
  const PathSegment& t = plan.segments[1];
  EXPECT_FALSE(t.capture);
  const RigidTransform mid = PoseAt(plan, 0.5 * (t.t0 + t.t1));
  EXPECT_NEAR(mid.translation().x(), 15, 1e-9);
  EXPECT_NEAR(std::abs(mid.linear().col(1).x()), 1, 1e-9);  // y_P points across, along x
  EXPECT_NEAR(mid.linear().col(2).z(), -1, 1e-12);          // still looking down
}

}  // namespace
}  // namespace povscan::robot
