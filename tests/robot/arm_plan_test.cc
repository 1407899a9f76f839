#include "robot/arm_plan.h"

#include <fstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::robot {
namespace {

ScanPlan SmallRaster() {
  ScanParams p;
  p.region_min = {-30, -40};
  p.region_max = {60, 40};
  p.frame_rate_hz = 10;  // 5 mm between frames
  return PlanScan(p, 50, 55);
}

RobotPlacement Viper(double x) {
  RobotPlacement r;
  r.arm = ArmByName("viper_s650");
  r.X_WB.translation() = Eigen::Vector3d(x, 0, 0);
  return r;
}

RigidTransform Tool() {
  RigidTransform X_FP = RigidTransform::Identity();
  X_FP.translation() = Eigen::Vector3d(0, 0, 100);
  return X_FP;
}

TEST(ArmPlanTest, EveryFrameGetsContinuousJointsOnOneBranchPerPass) {
  const ScanPlan plan = SmallRaster();
  const RobotPlacement robot = Viper(-420);
  const ArmPlan arm = PlanArm(robot, Tool(), plan);
  ASSERT_EQ(arm.samples.size(), plan.frames.size());
  for (size_t i = 0; i < arm.samples.size(); ++i) {
    // The joints put the probe where the scan wants it.
    const RigidTransform X_WP =
        robot.X_WB * ForwardKinematics(robot.arm, arm.samples[i].q) * Tool();
    EXPECT_TRUE(test::CompareMatrices(X_WP.matrix(), plan.frames[i].X_WP.matrix(), 1e-9))
        << "frame " << i;
    if (i == 0 || arm.samples[i].pass != arm.samples[i - 1].pass) continue;
    for (int j = 0; j < 6; ++j) {
      EXPECT_LT(std::abs(arm.samples[i].q[j] - arm.samples[i - 1].q[j]), 5.0)
          << "frame " << i << " J" << j + 1;
    }
  }
  EXPECT_GT(arm.min_wrist_margin_deg, 5);
  EXPECT_GT(arm.min_limit_margin_deg, 0);
  EXPECT_FALSE(arm.branch.empty());
}

TEST(ArmPlanTest, APassTakesTheNearestBranchThatHoldsForAllOfIt) {
  // Low and far to the side: from READY the nearest solution at the pass's first frame is
  // front/elbow-down/noflip, but on that branch the arm leaves its limits or comes within the
  // 5 deg margin of a singularity before the pass ends; back/elbow-up/flip holds throughout.
  PassSpec p;
  p.a = {100, -300};
  p.b = {250, -300};
  p.z_mm = 100;
  p.frame_rate_hz = 10;
  MotionLimits limits;
  limits.transit_speed_mm_s = 50;
  const ScanPlan plan = PlanPasses({p}, limits, std::nullopt);
  const RobotPlacement robot = Viper(0);
  const RigidTransform X_FP = Tool();
  auto flange = [&](const ScanFrame& f) { return f.X_WP * X_FP.inverse(); };
  IkSolution nearest;
  ASSERT_TRUE(NearestSolution(InverseKinematics(robot.arm, flange(plan.frames[0]), 5),
                              {0, -90, 180, 0, 0, 0},
                              nullptr,
                              &nearest));
  EXPECT_EQ(nearest.branch.Name(), "front/elbow-down/noflip");
  bool holds = true;
  Joints q = nearest.q;
  for (const ScanFrame& f : plan.frames) {
    IkSolution s;
    holds = holds &&
            NearestSolution(InverseKinematics(robot.arm, flange(f), 5), q, &nearest.branch, &s) &&
            !s.singular.Any();
    if (holds) q = s.q;
  }
  EXPECT_FALSE(holds);
  const ArmPlan arm = PlanArm(robot, X_FP, plan);
  EXPECT_EQ(arm.branch, "back/elbow-up/flip");
  ASSERT_EQ(arm.samples.size(), plan.frames.size());
  for (size_t i = 0; i < arm.samples.size(); ++i) {
    EXPECT_TRUE(
        test::CompareMatrices((ForwardKinematics(robot.arm, arm.samples[i].q) * X_FP).matrix(),
                              plan.frames[i].X_WP.matrix(),
                              1e-6));
    for (int k = 0; k < 6; ++k) {
      EXPECT_GE(arm.samples[i].q[k], robot.arm.lower[k]);
      EXPECT_LE(arm.samples[i].q[k], robot.arm.upper[k]);
      if (i > 0) EXPECT_LT(std::abs(arm.samples[i].q[k] - arm.samples[i - 1].q[k]), 20) << i;
    }
  }
}

TEST(ArmPlanTest, OutOfReachIsRefusedWithTheFirstFrame) {
  try {
    PlanArm(Viper(-2000), Tool(), SmallRaster());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame 0 (pass 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of reach"), std::string::npos) << e.what();
  }
}

TEST(ArmPlanTest, CsvAndVPlusListing) {
  const ScanPlan plan = SmallRaster();
  const ArmPlan arm = PlanArm(Viper(-420), Tool(), plan);
  const auto dir = test::TempDir("arm");
  WriteJointCsv(arm, dir / "joints.csv");
  WriteVPlusListing(arm, plan, 50, dir / "scan.v2");
  std::ifstream csv(dir / "joints.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("time_s,pass,tool_x_mm,", 0), 0u) << header;
  EXPECT_NE(header.find(",flange_x_mm,"), std::string::npos) << header;
  EXPECT_NE(header.find(",j6_deg,table_deg"), std::string::npos) << header;
  int rows = 0;
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_EQ(rows, static_cast<int>(plan.frames.size()));
  // The tool's location is the flange's times the TOOL transform, i.e. the probe's pose.
  for (size_t i = 0; i < arm.samples.size(); i += 17) {
    const RigidTransform X_BT = ToTransform(arm.samples[i].tool);
    EXPECT_TRUE(test::CompareMatrices(
        X_BT.matrix(), (ToTransform(arm.samples[i].flange) * Tool()).matrix(), 1e-9));
    EXPECT_TRUE(test::CompareMatrices(
        (Viper(-420).X_WB * X_BT).matrix(), plan.frames[i].X_WP.matrix(), 1e-9));
  }
  std::ifstream v2(dir / "scan.v2");
  const std::string text((std::istreambuf_iterator<char>(v2)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind(".PROGRAM scan()", 0), 0u);
  EXPECT_NE(text.find("TOOL TRANS(0.000, 0.000, 100.000, 0.000, 0.000, 0.000)"), std::string::npos)
      << text;
  size_t moves = 0;
  for (size_t p = text.find("MOVES TRANS("); p != std::string::npos;
       p = text.find("MOVES TRANS(", p + 1))
    ++moves;
  EXPECT_EQ(moves, 2u * static_cast<size_t>(plan.passes));  // each pass's start and end
  EXPECT_NE(text.find(".END"), std::string::npos);
  EXPECT_EQ(text.find("-0.000,"), std::string::npos);
}

TEST(ArmPlanTest, PlacementFromYaml) {
  const RobotPlacement r =
      LoadRobotPlacement(LoadYamlString("model: viper_s850\npose: { xyz: [-400, 10, 0] }"));
  EXPECT_EQ(r.arm.name, "viper_s850");
  EXPECT_EQ(r.X_WB.translation().y(), 10);
  EXPECT_THROW(LoadRobotPlacement(LoadYamlString("model: puma560")), Error);
  EXPECT_THROW(LoadRobotPlacement(LoadYamlString("pose: {}")), Error);
}

}  // namespace
}  // namespace povscan::robot
