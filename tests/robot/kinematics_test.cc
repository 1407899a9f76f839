#include "robot/kinematics.h"

#include <random>
#include <set>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::robot {
namespace {

using Eigen::Vector3d;
using test::CompareMatrices;

double Wrap(double deg) { return std::remainder(deg, 360.0); }

TEST(KinematicsTest, ZeroPoseByHand) {
  // All zeros: upper arm along +x, forearm straight up, flange pointing up.
  const ArmModel s650 = ArmByName("viper_s650");
  const RigidTransform X = ForwardKinematics(s650, {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(CompareMatrices(X.translation(), Vector3d(75 + 270 - 90, 0, 335 + 295 + 80), 1e-12));
  EXPECT_TRUE(CompareMatrices(X.linear(), Eigen::Matrix3d::Identity(), 1e-15));
  const RigidTransform X850 = ForwardKinematics(ArmByName("viper_s850"), {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(
      CompareMatrices(X850.translation(), Vector3d(75 + 365 - 90, 0, 335 + 405 + 80), 1e-12));
}

TEST(KinematicsTest, HandCheckedPoses) {
  const ArmModel a = ArmByName("viper_s650");
  // Upper arm up (q2 = -90) and the forearm straight up with it (q3 = 90): the wrist centre is at
  // (a1 - a3, 0, d1 + a2 + d4), the flange above it.
  RigidTransform X = ForwardKinematics(a, {0, -90, 90, 0, 0, 0});
  EXPECT_TRUE(CompareMatrices(X.translation(), Vector3d(75 - 90, 0, 335 + 270 + 295 + 80), 1e-9));
  // Forearm forward (q3 = 180): the wrist centre is at (a1 + d4, 0, d1 + a2 + a3) and the flange
  // points along +x.
  X = ForwardKinematics(a, {0, -90, 180, 0, 0, 0});
  EXPECT_TRUE(CompareMatrices(X.translation(), Vector3d(75 + 295 + 80, 0, 335 + 270 + 90), 1e-9));
  EXPECT_TRUE(CompareMatrices(Vector3d(X.linear().col(2)), Vector3d(1, 0, 0), 1e-12));
  // Joint 1 at 90 turns everything about z onto +y.
  X = ForwardKinematics(a, {90, 0, 0, 0, 0, 0});
  EXPECT_TRUE(CompareMatrices(X.translation(), Vector3d(0, 255, 710), 1e-9));
  // Joint 5 at 90 tilts the flange forward: it points along +x, 80 mm from the wrist centre.
  X = ForwardKinematics(a, {0, 0, 0, 0, 90, 0});
  EXPECT_TRUE(CompareMatrices(X.translation(), Vector3d(255 + 80, 0, 630), 1e-9));
}

TEST(KinematicsTest, ForwardThenInverseReturnsTheInput) {
  std::mt19937 rng(11);
  for (const char* name : {"viper_s650", "viper_s850"}) {
    const ArmModel a = ArmByName(name);
    int checked = 0;
    for (int n = 0; n < 3000; ++n) {
      Joints q;
      for (int i = 0; i < 6; ++i)
        q[i] = std::uniform_real_distribution<double>(a.lower[i] * 0.95, a.upper[i] * 0.95)(rng);
      q[3] = Wrap(q[3]);
      q[5] = Wrap(q[5]);
      const RigidTransform X = ForwardKinematics(a, q);
      const auto sols = InverseKinematics(a, X);
      if (sols.empty()) {
        ADD_FAILURE() << "no solution for a pose FK produced";
        continue;
      }
      if (sols[0].singular.Any()) continue;  // covered by the singularity tests
      ++checked;
      double best = 1e300;
      for (const auto& s : sols) {
        // Every solution reaches the pose ...
        const RigidTransform Y = ForwardKinematics(a, s.q);
        EXPECT_TRUE(CompareMatrices(Y.translation(), X.translation(), 1e-9)) << s.branch.Name();
        EXPECT_TRUE(CompareMatrices(Y.linear(), X.linear(), 1e-12)) << s.branch.Name();
        double d = 0;
        for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(std::remainder(s.q[i] - q[i], 360.0)));
        best = std::min(best, d);
      }
      // ... and one of them is the input.
      EXPECT_LT(best, 1e-9) << name;
    }
    EXPECT_GT(checked, 2500) << name;
  }
}

TEST(KinematicsTest, EightDistinctBranches) {
  // A wrist centre 200 mm from joint 1's axis at shoulder height: reachable from the front and,
  // reaching over, from the back.
  const ArmModel a = ArmByName("viper_s850");
  RigidTransform X = RigidTransform::Identity();
  X.linear() = RotationFromZyz(30, 60, 10);
  X.translation() =
      Vector3d(200 * std::cos(0.35), 200 * std::sin(0.35), 400) + 80 * X.linear().col(2);
  const auto sols = InverseKinematics(a, X);
  ASSERT_EQ(sols.size(), 8u);
  std::set<std::string> names;
  for (const auto& s : sols) {
    names.insert(s.branch.Name());
    EXPECT_TRUE(CompareMatrices(ForwardKinematics(a, s.q).matrix(), X.matrix(), 1e-9))
        << s.branch.Name();
  }
  EXPECT_EQ(names.size(), 8u);
  // The wrist flip is q4 + 180, -q5, q6 + 180.
  for (const auto& s : sols) {
    if (s.branch.wrist_flip) continue;
    for (const auto& f : sols) {
      if (!f.branch.wrist_flip || f.branch.front != s.branch.front ||
          f.branch.elbow_up != s.branch.elbow_up)
        continue;
      EXPECT_NEAR(f.q[4], -s.q[4], 1e-9);
      EXPECT_NEAR(std::remainder(f.q[3] - s.q[3] - 180, 360.0), 0, 1e-9);
      EXPECT_NEAR(std::remainder(f.q[5] - s.q[5] - 180, 360.0), 0, 1e-9);
    }
  }
}

TEST(KinematicsTest, LimitsAndReach) {
  const ArmModel a = ArmByName("viper_s650");
  // Far out of reach.
  RigidTransform X = RigidTransform::Identity();
  X.translation() = Vector3d(2000, 0, 300);
  EXPECT_TRUE(InverseKinematics(a, X).empty());
  // q1 = 175 is beyond the +/-170 limit: solutions exist but the front ones are refused.
  X = ForwardKinematics(a, {175, -30, 120, 0, 45, 0});
  bool front_within = false;
  for (const auto& s : InverseKinematics(a, X))
    if (s.branch.front) front_within |= s.within_limits;
  EXPECT_FALSE(front_within);
  // The nearest solution to a previous joint vector keeps the branch.
  const Joints q = {10, -40, 100, 20, 30, 5};
  IkSolution s;
  ASSERT_TRUE(NearestSolution(InverseKinematics(a, ForwardKinematics(a, q)), q, nullptr, &s));
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(s.q[i], q[i], 1e-9);
}

TEST(KinematicsTest, SingularitiesAreReportedNotDividedBy) {
  const ArmModel a = ArmByName("viper_s650");
  // Wrist: q5 = 0.
  auto sols = InverseKinematics(a, ForwardKinematics(a, {10, -30, 100, 25, 0, 40}));
  ASSERT_FALSE(sols.empty());
  int wrist_singular = 0;
  for (const auto& s : sols) {
    // On the input's arm branch q5 = 0: q4 + q6 is all that is determined.
    if (s.branch.front && s.branch.elbow_up == sols[0].branch.elbow_up)
      wrist_singular += s.singular.wrist;
    EXPECT_TRUE(CompareMatrices(ForwardKinematics(a, s.q).matrix(),
                                ForwardKinematics(a, {10, -30, 100, 25, 0, 40}).matrix(),
                                1e-9));
  }
  EXPECT_GE(wrist_singular, 1);
  // Shoulder: the wrist centre on joint 1's axis (q2 = -90 puts the upper arm up; q3 chosen so that
  // the forearm brings the wrist centre back over the base: a1 - a3 cos + d4 sin = 0).
  const double q3 = RadToDeg(std::atan2(-75.0, std::sqrt(295.0 * 295 + 90 * 90 - 75 * 75)) +
                             std::atan2(90.0, 295.0)) +
                    90;
  sols = InverseKinematics(a, ForwardKinematics(a, {0, -90, q3, 0, 30, 0}));
  ASSERT_FALSE(sols.empty());
  EXPECT_TRUE(sols[0].singular.shoulder);
  // Elbow: stretched straight (q3 - beta = 90 deg).
  sols = InverseKinematics(
      a, ForwardKinematics(a, {0, -45, 90 + RadToDeg(std::atan2(90.0, 295.0)), 0, 30, 0}));
  ASSERT_FALSE(sols.empty());
  EXPECT_TRUE(sols[0].singular.elbow);
  EXPECT_THROW(ArmByName("viper_s1700"), Error);
}

}  // namespace
}  // namespace povscan::robot
