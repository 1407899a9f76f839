// Collision and clearance checks: exact distances for simple shapes, a collision that is caught
// and a near miss that is not, for the probe and for the arm.

#include "robot/collision.h"

#include <gmock/gmock.h>

#include "core/error.h"
#include "robot/arm_plan.h"
#include "robot/rotary_table.h"
#include "robot/scan_path.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::robot {
namespace {

using Eigen::Vector3d;
using test::ErrorOf;
using ::testing::AllOf;
using ::testing::HasSubstr;

Workpiece OneBox(const Vector3d& min, const Vector3d& max) {
  Workpiece w;
  w.parts.push_back(BoxSolid{min, max});
  return w;
}

TEST(ArmCapsulesTest, ChainFollowsTheKinematics) {
  const ArmModel arm = ArmByName("viper_s650");
  for (const Joints& q : {Joints{0, 0, 0, 0, 0, 0}, Joints{30, -70, 150, 20, 40, -10}}) {
    const auto caps = ArmCapsules(arm, q);
    ASSERT_EQ(caps.size(), 6u);
    for (size_t i = 1; i < caps.size(); ++i)
      EXPECT_TRUE(test::CompareMatrices(caps[i].a, caps[i - 1].b, 1e-12)) << caps[i].name;
    EXPECT_TRUE(
        test::CompareMatrices(caps.back().b, ForwardKinematics(arm, q).translation(), 1e-9));
  }
  // Zero pose: the upper arm lies along +x at shoulder height, the forearm points up.
  const auto caps = ArmCapsules(arm, {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(test::CompareMatrices(caps[2].a, Vector3d(75, 0, 335), 1e-12));
  EXPECT_TRUE(test::CompareMatrices(caps[2].b, Vector3d(75 + 270, 0, 335), 1e-12));
  EXPECT_TRUE(test::CompareMatrices(caps[4].b, Vector3d(75 + 270 - 90, 0, 335 + 295), 1e-12));
}

TEST(CollisionWorldTest, DistancesOfSimpleShapesAreExact) {
  const CollisionWorld box(OneBox({-50, -50, 0}, {50, 50, 20}));
  // A horizontal capsule of radius 10 whose axis is 30 mm above the top: 20 mm clear.
  const Capsule c{"bar", {-20, 0, 50}, {20, 0, 50}, 10};
  Clearance r = box.Query({c}, OrientedBox{});
  OrientedBox far;
  far.X.translation() = Vector3d(0, 0, 1000);
  r = box.Query({c}, far);
  EXPECT_NEAR(r.distance_mm, 20, 1e-6);
  EXPECT_EQ(r.body, "bar");
  EXPECT_EQ(r.obstacle, "workpiece part 0 (box)");
  // A box 3 mm above the top, then sunk 2 mm into it.
  OrientedBox b;
  b.half = {5, 5, 5};
  b.X.translation() = Vector3d(0, 0, 28);
  EXPECT_NEAR(box.Query({}, b).distance_mm, 3, 1e-6);
  b.X.translation() = Vector3d(0, 0, 23);
  r = box.Query({}, b);
  EXPECT_LT(r.distance_mm, 0);
  EXPECT_EQ(r.body, "probe");

  // The same box as a triangle mesh: same distance, and a capsule wholly inside is caught.
  Workpiece mesh;
  mesh.parts.push_back(MakeBoxMesh({-50, -50, 0}, Eigen::Vector3d(100, 100, 20).asDiagonal()));
  const CollisionWorld m(mesh, {"the mould"});
  EXPECT_NEAR(m.Query({c}, far).distance_mm, 20, 1e-6);
  EXPECT_EQ(m.Query({c}, far).obstacle, "the mould");
  const Capsule buried{"buried", {-5, 0, 10}, {5, 0, 10}, 2};
  r = m.Query({buried}, far);
  EXPECT_TRUE(r.inside);
  EXPECT_LT(r.distance_mm, 0);
}

ScanPlan RasterOver(double z_top) {
  ScanParams p;
  p.region_min = {-30, -40};
  p.region_max = {30, 40};
  p.frame_rate_hz = 10;
  p.standoff_mm = 150;
  return PlanScan(p, z_top, 55);
}

TEST(CheckClearanceTest, ProbeHittingAPostIsRefusedANearMissIsNot) {
  Probe probe;  // one camera at the origin: the housing is O and the flange, grown by 20 mm
  probe.cameras.resize(1);
  OrientedBox housing = ProbeHousing(probe, 20);
  EXPECT_TRUE(test::CompareMatrices(housing.half, Vector3d(20, 20, 20), 1e-12));
  // The plan flies the laser origin at z = 50 + 150; the housing's bottom is 20 mm lower.
  const ScanPlan plan = RasterOver(50);
  Workpiece part = OneBox({-60, -60, 0}, {60, 60, 50});
  // A post under the second pass reaching 4 mm below the housing's bottom (margin 5): refused.
  const double bottom = 200 - 20;
  part.parts.push_back(BoxSolid{{10, -5, 50}, {20, 5, bottom - 4}});
  {
    const CollisionWorld world(part);
    const std::string e = ErrorOf([&] { CheckClearance(plan, housing, world, 5); });
    EXPECT_THAT(e,
                AllOf(HasSubstr("pass 1"),
                      HasSubstr("too close: the probe is 4"),
                      HasSubstr("workpiece part 1 (box)"),
                      HasSubstr("margin 5 mm")));
  }
  // 6 mm below: passes, and the report says 6 mm, by the probe, over the post.
  std::get<BoxSolid>(part.parts[1]).max.z() = bottom - 6;
  const CollisionWorld world(part);
  const ClearanceReport r = CheckClearance(plan, housing, world, 5);
  EXPECT_NEAR(r.closest.distance_mm, 6, 1e-6);
  EXPECT_EQ(r.closest.body, "probe");
  EXPECT_EQ(r.closest.obstacle, "workpiece part 1 (box)");
  EXPECT_GE(r.frame, 0);
  EXPECT_EQ(plan.frames[r.frame].pass, 1);
  EXPECT_GT(r.poses_checked, static_cast<int>(plan.frames.size()));  // transits too
}

TEST(CheckClearanceTest, ArmHittingAnObstacleIsRefusedANearMissIsNot) {
  const ScanPlan plan = RasterOver(50);
  RobotPlacement robot;
  robot.arm = ArmByName("viper_s650");
  robot.X_WB.translation() = Vector3d(-420, 0, 0);
  RigidTransform X_FP = RigidTransform::Identity();
  X_FP.translation() = Vector3d(0, 0, 100);
  const ArmPlan arm = PlanArm(robot, X_FP, plan);
  Probe probe;
  probe.cameras.resize(1);
  probe.X_FP = X_FP;
  const OrientedBox housing = ProbeHousing(probe, 20);
  // A 10 mm cube on the upper arm's axis at the first frame: the arm hits it there.
  const auto caps = ArmCapsules(robot.arm, arm.samples[0].q);
  const Vector3d m = robot.X_WB * (0.5 * (caps[2].a + caps[2].b));
  Workpiece part = OneBox({-60, -60, 0}, {60, 60, 50});
  part.parts.push_back(BoxSolid{m - Vector3d::Constant(5), m + Vector3d::Constant(5)});
  {
    const CollisionWorld world(part);
    const std::string e =
        ErrorOf([&] { CheckClearance(plan, housing, world, 5, &robot, X_FP, &arm); });
    EXPECT_THAT(e, AllOf(HasSubstr("frame 0"), HasSubstr("collision: the upper_arm overlaps")));
  }
  // Without the arm in the check the same scene passes (only the probe is tested).
  {
    const CollisionWorld world(part);
    EXPECT_NO_THROW(CheckClearance(plan, housing, world, 5));
  }
  // Near miss: a 5 mm sphere beside the upper arm, 6 mm from its surface (radius 60), at the
  // first frame alone: passes with 6 mm reported for the upper arm.
  ScanPlan one = plan;
  TruncatePlan(1, &one);
  ArmPlan arm1 = arm;
  arm1.samples.resize(1);
  const Vector3d d = (caps[2].b - caps[2].a).normalized();
  const Vector3d n = robot.X_WB.linear() * d.cross(Vector3d::UnitZ()).normalized();
  part.parts.back() = SphereSolid{m + (60 + 6 + 5) * n, 5};
  const CollisionWorld world(part);
  const ClearanceReport r = CheckClearance(one, housing, world, 5, &robot, X_FP, &arm1);
  EXPECT_NEAR(r.closest.distance_mm, 6, 1e-6);
  EXPECT_EQ(r.closest.body, "upper_arm");
  EXPECT_EQ(r.closest.obstacle, "workpiece part 1 (sphere)");
}

// Measuring only where the margin could fail gives every verdict of measuring everywhere: the
// same first refused pose (the same message), or a pass; it measures fewer poses, and the closest
// approach it reports is never below the true one.
TEST(CheckClearanceTest, MeasuringWhereTheMarginCouldFailGivesTheSameVerdicts) {
  Probe probe;
  probe.cameras.resize(1);
  const OrientedBox housing = ProbeHousing(probe, 20);
  const ScanPlan plan = RasterOver(50);
  RobotPlacement robot;
  robot.arm = ArmByName("viper_s650");
  robot.X_WB.translation() = Vector3d(-420, 0, 0);
  const ArmPlan arm = PlanArm(robot, RigidTransform::Identity(), plan);
  const double bottom = 200 - 20;  // the housing's bottom over the plate
  int refused = 0, passed = 0, measured = 0, checked = 0;
  // Posts under each pass and transit, from 3 mm into the margin to 4 mm clear of it.
  for (double x : {-25.0, -8.0, 10.0, 27.0})
    for (double y : {-38.0, 0.0, 33.0})
      for (double gap : {2.0, 4.5, 5.5, 9.0}) {
        Workpiece part = OneBox({-60, -60, 0}, {60, 60, 50});
        part.parts.push_back(BoxSolid{{x - 4, y - 4, 50}, {x + 4, y + 4, bottom - gap}});
        const CollisionWorld world(part);
        for (const bool with_arm : {false, true}) {
          const RobotPlacement* r = with_arm ? &robot : nullptr;
          const ArmPlan* a = with_arm ? &arm : nullptr;
          ClearanceReport every, bound;
          auto refusal = [&](ClearanceQuery q, ClearanceReport* out) -> std::string {
            try {
              *out = CheckClearance(plan, housing, world, 5, r, {}, a, 0.02, q);
              return "";
            } catch (const Error& e) {
              return e.what();
            }
          };
          const std::string e_every = refusal(ClearanceQuery::kEveryPose, &every);
          const std::string e_bound = refusal(ClearanceQuery::kWhereMarginCouldFail, &bound);
          EXPECT_EQ(e_bound, e_every) << "post at " << x << ", " << y << ", gap " << gap;
          if (!e_every.empty()) {
            ++refused;
            continue;
          }
          ++passed;
          EXPECT_EQ(every.poses_measured, every.poses_checked);
          EXPECT_EQ(bound.poses_checked, every.poses_checked);
          EXPECT_LT(bound.poses_measured, every.poses_checked);
          measured += bound.poses_measured;
          checked += bound.poses_checked;
          EXPECT_GE(bound.closest.distance_mm, every.closest.distance_mm - 1e-9);
        }
      }
  // Both verdicts occur (the posts reach under the passes and between them).
  EXPECT_GT(refused, 10);
  EXPECT_GT(passed, 10);
  EXPECT_LT(measured, checked / 2) << measured << " of " << checked << " poses measured";
}

// The same on a rotary table turning between its two angles (the part in the table frame), with
// posts that are triangle meshes: refused at the same pose, or passed.
TEST(CheckClearanceTest, MeasuringWhereTheMarginCouldFailHoldsOnATableWithMeshes) {
  Probe probe;
  probe.cameras.resize(1);
  const OrientedBox housing = ProbeHousing(probe, 20);
  ScanParams sp;
  sp.region_min = {-30, -40};
  sp.region_max = {30, 40};
  sp.frame_rate_hz = 10;
  sp.standoff_mm = 150;
  sp.table_angles = {0, 90};
  RotaryTable table;
  table.top_z_mm = 0;
  const ScanPlan plan = PlanScan(sp, 50, 55, table);
  ASSERT_TRUE(plan.table.has_value());
  const double bottom = 200 - 20;
  int refused = 0, passed = 0;
  for (double x : {-20.0, 12.0})
    for (double y : {-30.0, 5.0})
      for (double gap : {3.0, 6.0}) {
        Workpiece part = OneBox({-60, -60, 0}, {60, 60, 50});
        part.parts.push_back(
            MakeBoxMesh({x - 4, y - 4, 50}, Eigen::Vector3d(8, 8, bottom - gap - 50).asDiagonal()));
        part.parts.push_back(table.Disc());
        const CollisionWorld world(part);
        auto refusal = [&](ClearanceQuery q) -> std::string {
          try {
            CheckClearance(plan, housing, world, 5, nullptr, {}, nullptr, 0.02, q);
            return "";
          } catch (const Error& e) {
            return e.what();
          }
        };
        const std::string every = refusal(ClearanceQuery::kEveryPose);
        EXPECT_EQ(refusal(ClearanceQuery::kWhereMarginCouldFail), every)
            << "post at " << x << ", " << y << ", gap " << gap;
        ++(every.empty() ? passed : refused);
      }
  EXPECT_GT(refused, 0);
  EXPECT_GT(passed, 0);
}

}  // namespace
}  // namespace povscan::robot
