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
  p.acceleration_mm_s2 = 0;  // constant speed: the numbers below are exact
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
  // The return pass moves along -y. By default the probe keeps its heading and travels
  // backwards; with turn_round it turns to face the motion.
  const auto& R1 = plan.frames[200].X_WP.linear();
  EXPECT_TRUE(test::CompareMatrices(R1.col(1), Vector3d(0, 1, 0), 1e-15));
  EXPECT_LT(plan.frames[201].X_WP.translation().y(), plan.frames[200].X_WP.translation().y());
  ScanParams turning = Raster();
  turning.turn_round = true;
  const ScanPlan turned = PlanScan(turning, 50, 55);
  EXPECT_TRUE(
      test::CompareMatrices(turned.frames[200].X_WP.linear().col(1), Vector3d(0, -1, 0), 1e-15));
  // The same positions at the same times either way (the transit is longer than the turn).
  for (size_t i = 0; i < plan.frames.size(); ++i)
    EXPECT_TRUE(test::CompareMatrices(
        turned.frames[i].X_WP.translation(), plan.frames[i].X_WP.translation(), 1e-9));
}

TEST(ScanPathTest, SpiralStaysNearTheRegionAndKeepsSpeed) {
  ScanParams p = Raster();
  p.pattern = ScanPattern::kSpiral;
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
      // Consecutive frames 0.5 mm apart along the arc (the chord is a little shorter), except
      // near the centre, where the probe's turn rate (360 deg/s) limits the speed: there the
      // tangent turns by v / r rad/s, so only beyond r = 50 / (2 pi) = 8 mm is 50 mm/s allowed.
      const double chord = (t - plan.frames[i - 1].X_WP.translation()).norm();
      const double r = std::hypot(t.x(), t.y());
      EXPECT_LE(chord, 0.5 + 1e-6);
      if (r > 12) {
        EXPECT_NEAR(chord, 0.5, 0.01) << "r = " << r;
      }
    }
  }
  // The spiral starts at the centre: its first frame is there.
  EXPECT_LT(plan.frames.front().X_WP.translation().head<2>().norm(), 1);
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
  p.turn_round = true;
  const ScanPlan plan = PlanScan(p, 50, 55);
  for (const auto& f : plan.frames)
    EXPECT_TRUE(test::CompareMatrices(PoseAt(plan, f.time_s).matrix(), f.X_WP.matrix(), 1e-9))
        << "frame " << f.index;
  // Mid-transition the probe is half-way across and half-way turned (yaw 90 of 180 degrees).
  const Move& t = plan.moves[1];
  EXPECT_FALSE(t.capture[0]);
  const RigidTransform mid = PoseAt(plan, 0.5 * (t.t0 + t.t1));
  EXPECT_NEAR(mid.translation().x(), 15, 1e-9);
  EXPECT_NEAR(std::abs(mid.linear().col(1).x()), 1, 1e-9);  // y_P points across, along x
  EXPECT_NEAR(mid.linear().col(2).z(), -1, 1e-12);          // still looking down
  // Without turning round, the heading stays put through the transit.
  p.turn_round = false;
  const ScanPlan straight = PlanScan(p, 50, 55);
  const Move& u = straight.moves[1];
  EXPECT_TRUE(test::CompareMatrices(
      PoseAt(straight, 0.5 * (u.t0 + u.t1)).linear(), straight.frames[0].X_WP.linear(), 1e-12));
}

TEST(TrapezoidTest, RampsCruisesAndBrakes) {
  const Trapezoid t{100, 50, 1000};  // ramps of 0.05 s and 1.25 mm
  EXPECT_NEAR(t.Duration(), 2 * 0.05 + (100 - 2.5) / 50, 1e-12);
  EXPECT_NEAR(t.DistanceAt(0.05), 1.25, 1e-12);
  EXPECT_NEAR(t.DistanceAt(0.025), 0.5 * 1000 * 0.025 * 0.025, 1e-12);
  EXPECT_NEAR(t.DistanceAt(t.Duration() - 0.05), 100 - 1.25, 1e-12);
  EXPECT_EQ(t.DistanceAt(-1), 0);
  EXPECT_EQ(t.DistanceAt(10), 100);
  // Too short to reach 50 mm/s: a triangle, peak speed sqrt(a L).
  const Trapezoid s{1, 50, 1000};
  EXPECT_NEAR(s.Duration(), 2 * std::sqrt(1.0 / 1000), 1e-12);
  EXPECT_NEAR(s.DistanceAt(0.5 * s.Duration()), 0.5, 1e-12);
  // No limit: constant speed.
  EXPECT_NEAR((Trapezoid{100, 50, 0}).Duration(), 2, 1e-12);
}

// Sampled along the whole path: speed <= the limit and |acceleration| <= the limit (finite
// differences of the laser origin's position).
TEST(ScanPathTest, TrajectoryRespectsSpeedAndAcceleration) {
  for (const ScanPattern pattern : {ScanPattern::kRaster, ScanPattern::kSpiral}) {
    ScanParams p = Raster();
    p.pattern = pattern;
    const std::string name = NameOf(ScanPatternNames(), pattern);
    p.acceleration_mm_s2 = 800;
    p.transit_speed_mm_s = 120;
    const ScanPlan plan = PlanScan(p, 50, 55);
    const double dt = 1e-3;
    double max_v = 0, max_a = 0;
    for (double t = dt; t + dt < plan.scan_time_s; t += dt) {
      const Vector3d a = PoseAt(plan, t - dt).translation(), b = PoseAt(plan, t).translation(),
                     c = PoseAt(plan, t + dt).translation();
      max_v = std::max(max_v, (c - a).norm() / (2 * dt));
      max_a = std::max(max_a, (c - 2 * b + a).norm() / (dt * dt));
    }
    // Transits may go at 120 mm/s (the raster's 44 mm one, without a turn, reaches it);
    // passes reach their 50 mm/s.
    EXPECT_LE(max_v, 120 * (1 + 1e-6)) << name;
    EXPECT_GT(max_v, 0.99 * 50) << name;
    // The spiral's centripetal acceleration adds to the ramps' (v^2 / r on its inner turns).
    if (pattern == ScanPattern::kRaster) {
      EXPECT_LE(max_a, 800 * (1 + 1e-3)) << name;
    }
  }
}

TEST(ScanPathTest, TriggersStayAtTheFrameRateThroughTheRamps) {
  ScanParams p = Raster();
  p.acceleration_mm_s2 = 500;  // 0.1 s and 2.5 mm to reach 50 mm/s
  const ScanPlan plan = PlanScan(p, 50, 55);
  const Trapezoid pass{80, 50, 500};
  const int per_pass = 1 + static_cast<int>(std::floor(pass.Duration() * 100 + 1e-9));
  ASSERT_EQ(plan.frames.size(), 2u * per_pass);
  for (int i = 1; i < per_pass; ++i)
    EXPECT_NEAR(plan.frames[i].time_s - plan.frames[i - 1].time_s, 0.01, 1e-12);
  // The first frames are dense (the probe speeds up from rest), the middle ones 0.5 mm apart.
  const auto y = [&](int i) { return plan.frames[i].X_WP.translation().y(); };
  EXPECT_NEAR(y(0), -40, 1e-12);
  EXPECT_NEAR(y(1) - y(0), 0.5 * 500 * 0.01 * 0.01, 1e-12);
  EXPECT_NEAR(y(per_pass / 2 + 1) - y(per_pass / 2), 0.5, 1e-9);
  const Trapezoid transit{44, 50, 500};
  EXPECT_NEAR(plan.scan_time_s, 2 * pass.Duration() + transit.Duration(), 1e-9);
}

TEST(ScanPathTest, RotaryTableTurnsBetweenPassesAndFramesCarryItsAngle) {
  RotaryTable table;
  table.center = {10, 0};
  table.speed_deg_s = 45;
  table.acceleration_deg_s2 = 0;
  ScanParams p = Raster();
  p.table_angles = {0, 90};
  EXPECT_THROW(PlanScan(p, 50, 55), Error);  // angles without a table
  const ScanPlan plan = PlanScan(p, 50, 55, table);
  ASSERT_EQ(plan.frames.size(), 4u * 161);
  EXPECT_EQ(plan.passes, 4);
  const ScanFrame& f0 = plan.frames[0];
  const ScanFrame& f1 = plan.frames[2 * 161];
  EXPECT_EQ(f0.table_deg, 0);
  EXPECT_TRUE(test::CompareMatrices(f0.X_TP.matrix(), f0.X_WP.matrix(), 1e-12));
  EXPECT_EQ(f1.table_deg, 90);
  // The second raster runs backwards from where the first ended, after a 2 s table turn (the
  // probe, travelling backwards, need not turn round).
  EXPECT_TRUE(test::CompareMatrices(
      f1.X_WP.translation(), plan.frames[2 * 161 - 1].X_WP.translation(), 1e-9));
  EXPECT_NEAR(f1.time_s - plan.frames[2 * 161 - 1].time_s, 90 / 45.0, 1e-9);
  // Turning round adds the probe's half turn on the spot (180 deg at 360 deg/s).
  p.turn_round = true;
  const ScanPlan turned = PlanScan(p, 50, 55, table);
  EXPECT_NEAR(
      turned.frames[2 * 161].time_s - turned.frames[2 * 161 - 1].time_s, 90 / 45.0 + 0.5, 1e-9);
  EXPECT_NEAR(TableAt(plan, plan.frames[2 * 161 - 1].time_s + 1.0), 45, 1e-9);
  // Relative to the part, the probe is turned by -90 degrees about the table axis.
  const Vector3d p_W = f1.X_WP.translation(), p_T = f1.X_TP.translation();
  EXPECT_NEAR(p_T.x(), 10 + p_W.y(), 1e-9);
  EXPECT_NEAR(p_T.y(), -(p_W.x() - 10), 1e-9);
  EXPECT_NEAR(p_T.z(), p_W.z(), 1e-12);
}

TEST(ScanPathTest, PassesTiltAboutTheirDirection) {
  PassSpec s;
  s.a = {0, 0};
  s.b = {0, 10};
  s.z_mm = 100;
  s.tilt_deg = 30;
  const ScanPlan plan = PlanPasses({s}, MotionLimits{});
  ASSERT_FALSE(plan.frames.empty());
  const Eigen::Matrix3d R = plan.frames[0].X_WP.linear();
  EXPECT_TRUE(test::CompareMatrices(R.col(1), Vector3d(0, 1, 0), 1e-12));  // still along +y
  // z_P turns towards x_P (= y_P x z_P = -x_W here) by 30 degrees, within the laser plane x-z.
  EXPECT_TRUE(test::CompareMatrices(
      R.col(2), Vector3d(-std::sin(M_PI / 6), 0, -std::cos(M_PI / 6)), 1e-12));
  PassSpec bad = s;
  bad.b = bad.a;
  EXPECT_THROW(PlanPasses({bad}, MotionLimits{}), Error);
  bad = s;
  bad.table_deg = 10;
  EXPECT_THROW(PlanPasses({bad}, MotionLimits{}), Error);
}

}  // namespace
}  // namespace povscan::robot
