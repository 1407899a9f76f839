// The one-scan sheet-of-light calibration on synthetic stripes of the ramp-and-pyramid target:
// exact samples from ray casting the true target, white noise of known sigma added.

#include "calib/sheet_of_light.h"

#include <gtest/gtest.h>

#include <random>

#include "core/ray_caster.h"
#include "core/sheet_of_light_target.h"
#include "tests/test_utilities/error_of.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::calib {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// A linear scan along y over the target at 150 mm standoff: flange poses and, per camera, the
// true stripe (the laser rays met with the target, projected), every 4th column's worth of rays.
struct Synthetic {
  Probe probe = test::PaperProbe();
  SheetOfLightTarget target;
  std::vector<SheetOfLightProfile> profiles;
  SheetOfLightState truth;
};

Synthetic MakeScan(double noise_px, int frames = 60) {
  Synthetic s;
  Workpiece w;
  for (const auto& m : s.target.Solids_W()) w.parts.push_back(m);
  const RayCaster caster(w);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, noise_px);
  const RigidTransform X_PF = s.probe.X_FP.inverse();
  for (int i = 0; i < frames; ++i) {
    RigidTransform X_WP = RigidTransform::Identity();
    X_WP.linear() = Eigen::Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal());  // z_P down
    X_WP.translation() = Vector3d(0, -33 + 66.0 * i / (frames - 1), 150);
    for (int k = 0; k < 2; ++k) {
      SheetOfLightProfile p;
      p.camera = k;
      p.X_WF = X_WP * X_PF;
      const CameraModel& cam = s.probe.cameras[k];
      for (double a = -14; a <= 14; a += 0.25) {  // laser fan angle, deg
        const Vector3d dir_P(std::sin(DegToRad(a)), 0, std::cos(DegToRad(a)));
        const auto hit = caster.Cast(X_WP.translation(), X_WP.linear() * dir_P);
        if (!hit) continue;
        const Vector3d p_C = cam.X_PC.inverse() * (X_WP.inverse() * hit->p_W);
        const Vector2d uv = cam.ProjectCamera(p_C);
        if (p_C.z() <= 0 || uv.x() < 0 || uv.x() > cam.width - 1 || uv.y() < 0 ||
            uv.y() > cam.height - 1)
          continue;
        p.uv.push_back(uv + Vector2d(noise(rng), noise(rng)));
      }
      s.profiles.push_back(p);
    }
  }
  s.truth.cameras = s.probe.cameras;
  for (const auto& c : s.probe.cameras) s.truth.X_FC.push_back(s.probe.X_FP * c.X_PC);
  const RigidTransform X_C0P = s.probe.cameras[0].X_PC.inverse();
  s.truth.plane_C0 = Plane(X_C0P.linear() * Vector3d::UnitY(), 0);
  s.truth.plane_C0.offset() = -s.truth.plane_C0.normal().dot(X_C0P.translation());
  return s;
}

// The truth moved by a fixed, realistic mounting error: 0.5 deg and 0.5 mm per camera, the plane
// turned 0.3 deg and moved 0.3 mm.
SheetOfLightState Perturbed(const SheetOfLightState& t) {
  SheetOfLightState s = t;
  for (size_t k = 0; k < s.X_FC.size(); ++k) {
    s.X_FC[k].linear() =
        s.X_FC[k].linear() *
        Eigen::AngleAxisd(DegToRad(0.5), Vector3d(1, k ? -2 : 2, 1).normalized()).matrix();
    s.X_FC[k].translation() += Vector3d(0.3, -0.4, k ? 0.2 : -0.2);
  }
  const Vector3d n =
      Eigen::AngleAxisd(DegToRad(0.3), t.plane_C0.normal().unitOrthogonal()) * t.plane_C0.normal();
  s.plane_C0 = Plane(n, t.plane_C0.offset() + 0.3);
  return s;
}

double PlaneNormalErrorDeg(const Plane& a, const Plane& b) {
  return RadToDeg(std::acos(std::min(1.0, std::abs(a.normal().dot(b.normal())))));
}

// The plane's offset error at the point of the true plane 150 mm out along the laser's axis.
double PlaneOffsetAt150Um(const Synthetic& s, const Plane& est) {
  const Vector3d at150 = s.probe.cameras[0].X_PC.inverse() * Vector3d(0, 0, 150);
  return 1000 * std::abs(est.signedDistance(at150));
}

TEST(SheetOfLightTest, NoiseFreeStripesRecoverThePerturbedPlaneAndPoses) {
  const Synthetic s = MakeScan(0);
  const auto r =
      CalibrateSheetOfLight(s.profiles, s.target.Triangles_W(), Perturbed(s.truth), {}, "test");
  EXPECT_GT(r.samples, 3000u);
  EXPECT_LT(r.rms_mm, 1e-4);
  EXPECT_LT(PlaneNormalErrorDeg(r.estimate.plane_C0, s.truth.plane_C0), 1e-4);
  EXPECT_LT(PlaneOffsetAt150Um(s, r.estimate.plane_C0), 0.1);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(AngleBetweenDeg(r.estimate.X_FC[k].linear(), s.truth.X_FC[k].linear()), 1e-3) << k;
    EXPECT_LT((r.estimate.X_FC[k].translation() - s.truth.X_FC[k].translation()).norm(), 1e-3) << k;
  }
}

TEST(SheetOfLightTest, WhiteNoiseOfAKnownSigmaLeavesBoundedErrors) {
  // 0.05 px per axis, about the renders' stripe error; the start 0.5 deg / 0.5 mm off. The
  // probe resolves about 0.27 mm of depth per row at 150 mm, so the RMS is about 0.05 x 270 um.
  const Synthetic s = MakeScan(0.05);
  const auto r =
      CalibrateSheetOfLight(s.profiles, s.target.Triangles_W(), Perturbed(s.truth), {}, "test");
  EXPECT_GT(r.rms_mm, 0.010);
  EXPECT_LT(r.rms_mm, 0.020);
  // Measured 0.0039 deg, 3.1 um, 0.018 / 0.016 deg, 0.048 / 0.044 mm (7860 samples).
  EXPECT_LT(PlaneNormalErrorDeg(r.estimate.plane_C0, s.truth.plane_C0), 0.01);
  EXPECT_LT(PlaneOffsetAt150Um(s, r.estimate.plane_C0), 6);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(AngleBetweenDeg(r.estimate.X_FC[k].linear(), s.truth.X_FC[k].linear()), 0.04) << k;
    EXPECT_LT((r.estimate.X_FC[k].translation() - s.truth.X_FC[k].translation()).norm(), 0.1) << k;
  }
}

TEST(SheetOfLightTest, FocalLengthsAreNotDeterminedByOneLinearScan) {
  // Noise-free samples, the truth as the start but camera 0's fx 0.1 % off: the estimate fits the
  // samples to well under a micrometre with other, wrong focal lengths and a turned plane, so one
  // linear scan does not determine fx and fy (docs/calibration.md).
  // 20 frames: a shorter linear scan, so that the test stays short under the sanitizers.
  const Synthetic s = MakeScan(0, 20);
  SheetOfLightState start = s.truth;
  start.cameras[0].fx *= 1.001;
  SheetOfLightParams prm;
  prm.intrinsics = SheetOfLightIntrinsics::kFocal;
  const auto r = CalibrateSheetOfLight(s.profiles, s.target.Triangles_W(), start, prm, "test");
  EXPECT_LT(r.rms_mm, 1e-6);
  EXPECT_GT(std::abs(r.estimate.cameras[0].fy / s.truth.cameras[0].fy - 1), 1e-4);
  EXPECT_GT(PlaneNormalErrorDeg(r.estimate.plane_C0, s.truth.plane_C0), 0.01);
}

TEST(SheetOfLightTest, RefusesTooFewSamplesAndAFlatTarget) {
  const Synthetic s = MakeScan(0, 4);  // 4 frames: a few hundred samples
  EXPECT_NE(test::ErrorOf([&] {
              SheetOfLightParams prm;
              prm.min_samples = 5000;
              CalibrateSheetOfLight(s.profiles, s.target.Triangles_W(), s.truth, prm, "src.yaml");
            }).find("src.yaml: too few stripe samples on the target's faces"),
            std::string::npos);
  // A target far from where the samples land: none is on its faces.
  SheetOfLightTarget away = s.target;
  away.X_WT.translation() = Vector3d(500, 0, 0);
  EXPECT_NE(test::ErrorOf([&] {
              CalibrateSheetOfLight(s.profiles, away.Triangles_W(), s.truth, {}, "src.yaml");
            }).find("too few stripe samples"),
            std::string::npos);
  // The plate alone (a plane): the plane's and the cameras' poses are not determined.
  const Synthetic full = MakeScan(0);
  auto tris = full.target.Triangles_W();
  tris.resize(12);  // the plate's box
  const std::string flat = test::ErrorOf(
      [&] { CalibrateSheetOfLight(full.profiles, tris, full.truth, {}, "src.yaml"); });
  EXPECT_NE(flat.find("src.yaml: degenerate target geometry"), std::string::npos) << flat;
}

}  // namespace
}  // namespace povscan::calib
