// The calibration estimators on synthetic data with known noise.

#include "calib/estimation.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::calib {
namespace {

using Eigen::Vector3d;

TEST(PlaneFitTest, RansacThenLeastSquaresRecoversTheLaserPlane) {
  // 2000 points on a plane with 2 um of Gaussian noise, plus 20 % gross outliers up to 5 mm off.
  const Plane truth(Vector3d(0.05, 0.99, -0.12).normalized(), 7.5);
  const Vector3d o = -truth.offset() * truth.normal();
  const Vector3d a = truth.normal().unitOrthogonal(), b = truth.normal().cross(a);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.002);
  std::uniform_real_distribution<double> in_plane(-40, 40), off(-5, 5);
  std::vector<Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p = o + in_plane(rng) * a + in_plane(rng) * b;
    pts.push_back(p + (i % 5 == 0 ? off(rng) : noise(rng)) * truth.normal());
  }
  const PlaneFit fit = FitPlane(pts, PlaneFitParams{}, "test");
  const double normal_deg =
      std::acos(std::min(1.0, std::abs(fit.plane.normal().dot(truth.normal())))) * 180 / M_PI;
  // Least squares over ~1600 inliers of 2 um noise spread over 80 mm: ~1e-4 deg, ~0.05 um.
  EXPECT_LT(normal_deg, 0.001);
  EXPECT_LT(std::abs(fit.plane.signedDistance(o)), 0.0005);  // mm
  EXPECT_NEAR(fit.rms_mm, 0.002, 0.0003);
  EXPECT_GE(fit.inliers, 1590u);
  EXPECT_LE(fit.inliers, 1610u);
  std::cerr << "[ measured ] plane normal " << normal_deg << " deg, offset "
            << 1000 * std::abs(fit.plane.signedDistance(o)) << " um, inliers " << fit.inliers
            << "\n";
}

TEST(PlaneFitTest, TooFewPointsIsAnError) {
  EXPECT_THROW(FitPlane({Vector3d(0, 0, 0), Vector3d(1, 0, 0)}, {}, "test"), Error);
}

RigidTransform Random(std::mt19937_64& rng, double angle_deg, double dist_mm) {
  std::normal_distribution<double> n(0, 1);
  RigidTransform X = RigidTransform::Identity();
  const Vector3d axis = Vector3d(n(rng), n(rng), n(rng)).normalized();
  X.linear() = Eigen::AngleAxisd(DegToRad(angle_deg) * n(rng), axis).matrix();
  X.translation() = dist_mm * Vector3d(n(rng), n(rng), n(rng));
  return X;
}

TEST(HandEyeTest, AllFiveMethodsRecoverTheCameraWithKnownNoise) {
  // Truth X_FC; 15 stations X_BF; the target X_BT fixed; X_CT = X_FC^-1 X_BF^-1 X_BT, perturbed
  // by 0.01 deg and 0.01 mm of noise (what PnP on a noise-free render achieves).
  std::mt19937_64 rng(3);
  RigidTransform X_FC = Random(rng, 30, 60);
  RigidTransform X_BT = RigidTransform::Identity();
  X_BT.translation() = Vector3d(420, 0, 0);
  std::vector<RigidTransform> X_BF, X_CT;
  for (int i = 0; i < 15; ++i) {
    RigidTransform F = RigidTransform::Identity();
    F.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitY()).matrix() * Random(rng, 20, 0).linear();
    F.translation() = Vector3d(420, 0, 300) + Random(rng, 0, 30).translation();
    X_BF.push_back(F);
    const RigidTransform X = X_FC.inverse() * F.inverse() * X_BT;
    X_CT.push_back(Random(rng, 0.01, 0.01 / std::sqrt(3.0)) * X);
  }
  for (auto m : kHandEyeMethods) {
    const auto solved = SolveHandEye(X_BF, X_CT, m, "test");
    ASSERT_TRUE(solved.has_value()) << HandEyeMethodName(m);
    const RigidTransform e = *solved;
    const double deg = AngleBetweenDeg(e.linear(), X_FC.linear());
    const double mm = (e.translation() - X_FC.translation()).norm();
    std::cerr << "[ measured ] " << HandEyeMethodName(m) << ": " << deg << " deg, " << mm
              << " mm\n";
    EXPECT_LT(deg, 0.02) << HandEyeMethodName(m);
    EXPECT_LT(mm, 0.05) << HandEyeMethodName(m);
  }
  // Without noise the methods are exact.
  std::vector<RigidTransform> exact;
  for (size_t i = 0; i < X_BF.size(); ++i)
    exact.push_back(X_FC.inverse() * X_BF[i].inverse() * X_BT);
  const auto e = SolveHandEye(X_BF, exact, HandEyeMethod::kPark, "test");
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(test::CompareMatrices(e->matrix(), X_FC.matrix(), 1e-6));
}

TEST(HandEyeTest, TooFewStationsIsAnError) {
  EXPECT_THROW(
      SolveHandEye(
          {RigidTransform::Identity()}, {RigidTransform::Identity()}, HandEyeMethod::kTsai, "test"),
      Error);
}

}  // namespace
}  // namespace povscan::calib
