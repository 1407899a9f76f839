// The refinement with the robot's poses on synthetic views with known corner noise.

#include "calib/robot_bundle.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace povscan::calib {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

RigidTransform Pose(const Vector3d& axis_angle_deg, const Vector3d& t) {
  RigidTransform X = RigidTransform::Identity();
  if (axis_angle_deg.norm() > 0)
    X.linear() =
        Eigen::AngleAxisd(DegToRad(axis_angle_deg.norm()), axis_angle_deg.normalized()).matrix();
  X.translation() = t;
  return X;
}

struct Scene {
  std::vector<CameraModel> cameras;
  RigidTransform X_FC0, X_C0C1, X_BT;
  std::vector<RigidTransform> X_BF;
  std::vector<Vector3d> p_T;  // an 11 x 8 grid of 4 mm
};

// Two distorted cameras of the probe's focal length (a 19 x 25 deg field) 60 mm apart looking at
// a board 150 mm away from 27 stations tilted up to 20 deg and turned about the optical axis.
Scene MakeScene() {
  Scene s;
  CameraModel c;
  c.fx = 1414;
  c.fy = 1411;
  c.cx = 242.3;
  c.cy = 316.8;
  c.distortion = {-0.12, 0.1, 0.0004, -0.0003, 0};
  s.cameras = {c, c};
  s.cameras[1].cx = 236.1;
  s.X_FC0 = Pose({10, -20, 5}, {30, -10, 80});
  s.X_C0C1 = Pose({0, 0, 40}, {60, 0, 10});
  s.X_BT = Pose({0, 0, 3}, {400, -20, 10});
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 11; ++x) s.p_T.emplace_back(4.0 * x, 4.0 * y, 0);
  const Vector3d centre(20, 14, 0);
  int k = 0;
  for (double depth : {-20.0, 0.0, 20.0})
    for (int j = 0; j < 9; ++j, ++k) {
      // Camera 0 looking at the board's centre from 150 + depth mm, tilted 20 deg (j > 0) towards
      // eight azimuths, turned about its axis by 1.3 rad more at each station.
      const double phi = 2 * M_PI * j / 8, tilt = j == 0 ? 0 : DegToRad(20);
      const Vector3d up(
          std::sin(tilt) * std::cos(phi), std::sin(tilt) * std::sin(phi), std::cos(tilt));
      const Vector3d z = -up, x0 = Vector3d(std::cos(1.3 * k), std::sin(1.3 * k), 0);
      const Vector3d x = (x0 - x0.dot(z) * z).normalized();
      RigidTransform X_TC = RigidTransform::Identity();
      X_TC.linear().col(0) = x;
      X_TC.linear().col(1) = z.cross(x);
      X_TC.linear().col(2) = z;
      X_TC.translation() = centre + (150 + depth) * up;
      s.X_BF.push_back(s.X_BT * X_TC * s.X_FC0.inverse());
    }
  return s;
}

RobotBundleProblem Observe(const Scene& s, double noise_px, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, noise_px);
  RobotBundleProblem p;
  p.X_BF = s.X_BF;
  const std::vector<RigidTransform> X_C0C = {RigidTransform::Identity(), s.X_C0C1};
  for (size_t k = 0; k < 2; ++k) {
    p.views.emplace_back();
    for (const auto& X_BF : s.X_BF) {
      TargetView v;
      const RigidTransform X_CT = (s.X_FC0 * X_C0C[k]).inverse() * X_BF.inverse() * s.X_BT;
      for (const auto& q : s.p_T) {
        v.p_T.push_back(q);
        v.uv.push_back(s.cameras[k].ProjectCamera(X_CT * q) + Vector2d(n(rng), n(rng)));
      }
      p.views[k].push_back(v);
    }
  }
  // Starting values off the truth by what Zhang's method and the closed-form hand-eye leave.
  p.cameras = s.cameras;
  for (auto& c : p.cameras) {
    c.fx *= 1.003;
    c.fy *= 0.998;
    c.cx += 2;
    c.cy -= 1.5;
    c.distortion.k1 += 0.01;
  }
  p.X_FC0 = s.X_FC0 * Pose({0.1, 0.05, -0.1}, {0.3, -0.2, 0.4});
  p.X_C0C = {RigidTransform::Identity(), s.X_C0C1 * Pose({0.05, 0, 0.05}, {0.2, 0.1, 0})};
  p.X_BT = s.X_BT * Pose({0, 0.1, 0}, {0.5, 0.5, -0.3});
  return p;
}

// The intrinsics refined too (bundle.refine_intrinsics).
RobotBundleParams WithIntrinsics() {
  RobotBundleParams p;
  p.refine_intrinsics = true;
  return p;
}

double Deg(const RigidTransform& a, const RigidTransform& b) {
  return AngleBetweenDeg(a.linear(), b.linear());
}
double Mm(const RigidTransform& a, const RigidTransform& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(RobotBundleTest, NoiseFreeViewsGiveTheTruthBack) {
  const Scene s = MakeScene();
  const auto r = RefineWithRobotPoses(Observe(s, 0, 1), WithIntrinsics(), "test");
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.cameras[k].fx, s.cameras[k].fx, 1e-5);
    EXPECT_NEAR(r.cameras[k].cx, s.cameras[k].cx, 1e-5);
    EXPECT_NEAR(r.cameras[k].distortion.k1, s.cameras[k].distortion.k1, 1e-7);
    EXPECT_LT(r.rms_px[k], 1e-6);
  }
  EXPECT_LT(Deg(r.X_FC0, s.X_FC0), 1e-6);
  EXPECT_LT(Mm(r.X_FC0, s.X_FC0), 1e-5);
  EXPECT_LT(Mm(r.X_C0C[1], s.X_C0C1), 1e-5);
}

TEST(RobotBundleTest, CornerNoiseOfANoiseFreeRenderStaysWithinTheTargets) {
  // 0.02 px of corner noise per axis (0.028 px RMS in the image plane), what
  // findChessboardCornersSB leaves on a noise-free render (docs/calibration.md). The issue's
  // targets: fx 0.05 %, principal point 0.3 px, k1 2 %, hand-eye 0.02 deg and 0.05 mm.
  const Scene s = MakeScene();
  const auto r = RefineWithRobotPoses(Observe(s, 0.02, 7), WithIntrinsics(), "test");
  for (int k = 0; k < 2; ++k) {
    const CameraModel &e = r.cameras[k], &t = s.cameras[k];
    std::cerr << "[ measured ] cam" << k << ": fx " << 100 * std::abs(e.fx / t.fx - 1) << " %, cx "
              << std::abs(e.cx - t.cx) << " px, cy " << std::abs(e.cy - t.cy) << " px, k1 "
              << 100 * std::abs(e.distortion.k1 / t.distortion.k1 - 1) << " %, rms " << r.rms_px[k]
              << " px\n";
    EXPECT_LT(std::abs(e.fx / t.fx - 1), 0.0005);
    EXPECT_LT(std::abs(e.fy / t.fy - 1), 0.0005);
    EXPECT_LT(std::abs(e.cx - t.cx), 0.3);
    EXPECT_LT(std::abs(e.cy - t.cy), 0.3);
    EXPECT_LT(std::abs(e.distortion.k1 / t.distortion.k1 - 1), 0.02);
    EXPECT_NEAR(r.rms_px[k], 0.02 * std::sqrt(2.0), 0.003);
  }
  std::cerr << "[ measured ] hand-eye " << Deg(r.X_FC0, s.X_FC0) << " deg, " << Mm(r.X_FC0, s.X_FC0)
            << " mm\n";
  EXPECT_LT(Deg(r.X_FC0, s.X_FC0), 0.02);
  EXPECT_LT(Mm(r.X_FC0, s.X_FC0), 0.05);
}

TEST(RobotBundleTest, NoViewsIsAnError) {
  RobotBundleProblem p = Observe(MakeScene(), 0, 1);
  for (auto& cam : p.views)
    for (auto& v : cam) v.reset();
  EXPECT_THROW(RefineWithRobotPoses(p, {}, "test"), Error);
}

}  // namespace
}  // namespace povscan::calib
