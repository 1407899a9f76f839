#include "core/pov_frame.h"

#include "core/pose.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan {
namespace {

using test::CompareMatrices;

TEST(PovFrameTest, WorldUpIsPovUp) {
  // POV-Ray's y is up; the world's z is up.
  EXPECT_TRUE(CompareMatrices(PovFromWorld(Eigen::Vector3d(0, 0, 1)), Eigen::Vector3d(0, 1, 0), 0));
  EXPECT_TRUE(CompareMatrices(PovFromWorld(Eigen::Vector3d(1, 2, 3)), Eigen::Vector3d(1, 3, 2), 0));
}

TEST(PovFrameTest, FlipsHandedness) {
  Eigen::Matrix3d S;
  for (int i = 0; i < 3; ++i) S.col(i) = PovFromWorld(Eigen::Vector3d::Unit(i));
  EXPECT_DOUBLE_EQ(S.determinant(), -1.0);
  // x cross y = z in the world becomes x cross z = y in POV's left-handed frame: the cross product
  // of the images is minus the image of the cross product.
  const Eigen::Vector3d a(0.3, -1, 2), b(1.5, 0.2, -0.7);
  EXPECT_TRUE(
      CompareMatrices(PovFromWorld(a).cross(PovFromWorld(b)), -PovFromWorld(a.cross(b)), 1e-15));
}

TEST(PovFrameTest, IsAnInvolution) {
  const Eigen::Vector3d p(4, -5, 6);
  EXPECT_TRUE(CompareMatrices(WorldFromPov(PovFromWorld(p)), p, 0));
}

TEST(PovFrameTest, FrameMapAgreesWithPointMap) {
  const RigidTransform X_WF = ToTransform({10, 20, 30, 15, 40, -70});
  const Eigen::Vector3d p_F(1, 2, 3);
  EXPECT_TRUE(
      CompareMatrices(PovFromFrame(X_WF) * p_F, PovFromWorld(Eigen::Vector3d(X_WF * p_F)), 1e-12));
}

TEST(PovFrameTest, MotionOnPovCoordinatesMatchesTheWorldMotion) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.3, 0.9).normalized()).matrix();
  X.translation() = Eigen::Vector3d(4, -5, 6);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(-7, 0.5, 11)}) {
    const Eigen::Vector3d moved = PovMotion(X) * PovFromWorld(p);
    EXPECT_TRUE(test::CompareMatrices(moved, PovFromWorld(X * p), 1e-12));
  }
}

}  // namespace
}  // namespace povscan
