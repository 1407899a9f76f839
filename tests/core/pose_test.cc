#include "core/pose.h"

#include <random>

#include "tests/test_utilities/eigen_matchers.h"

namespace povscan {
namespace {

using test::CompareMatrices;

TEST(PoseTest, ZyzMatchesHandComposition) {
  // Rz(90) Ry(90) Rz(0) maps x -> (0,0,-1) rotated by 90 about z: x_new = Rz(90) * (0,0,-1).
  const Eigen::Matrix3d R = RotationFromZyz(90, 90, 0);
  EXPECT_TRUE(CompareMatrices(R * Eigen::Vector3d::UnitX(), Eigen::Vector3d(0, 0, -1), 1e-15));
  EXPECT_TRUE(CompareMatrices(R * Eigen::Vector3d::UnitZ(), Eigen::Vector3d(0, 1, 0), 1e-15));
  EXPECT_TRUE(CompareMatrices(R * Eigen::Vector3d::UnitY(), Eigen::Vector3d(-1, 0, 0), 1e-15));
}

TEST(PoseTest, VPlusRoundTripRandom) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ang(-179.9, 179.9), pit(0.01, 179.99), pos(-1000, 1000);
  for (int i = 0; i < 2000; ++i) {
    const VPlusLocation l{pos(rng), pos(rng), pos(rng), ang(rng), pit(rng), ang(rng)};
    const VPlusLocation back = ToVPlus(ToTransform(l));
    EXPECT_NEAR(back.x, l.x, 1e-9);
    EXPECT_NEAR(back.yaw, l.yaw, 1e-7);
    EXPECT_NEAR(back.pitch, l.pitch, 1e-7);
    EXPECT_NEAR(back.roll, l.roll, 1e-7);
  }
}

TEST(PoseTest, GimbalLockKeepsTheRotation) {
  for (double pitch : {0.0, 180.0}) {
    for (double yaw : {-170.0, -30.0, 0.0, 45.0, 179.0}) {
      const VPlusLocation l{1, 2, 3, yaw, pitch, 25};
      const RigidTransform X = ToTransform(l);
      const VPlusLocation back = ToVPlus(X);
      EXPECT_EQ(back.roll, 0);
      EXPECT_EQ(back.pitch, pitch);
      EXPECT_TRUE(CompareMatrices(ToTransform(back).matrix(), X.matrix(), 1e-12))
          << "yaw " << yaw << " pitch " << pitch;
    }
  }
}

TEST(PoseTest, FormatsSixNumbers) {
  EXPECT_EQ(FormatVPlus({1, 2, 3, 4, 5, 6}, 1), "1.0 2.0 3.0 4.0 5.0 6.0");
}

}  // namespace
}  // namespace povscan
