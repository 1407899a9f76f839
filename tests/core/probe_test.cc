#include "core/probe.h"

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan {
namespace {

using Eigen::Vector3d;

using test::PaperProbe;

TEST(ProbeTest, ReproducesThePapersFigures) {
  const Probe p = PaperProbe();
  ASSERT_EQ(p.cameras.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    // ComputeFieldOfView projects the four sensor corners onto the laser plane.
    const FieldOfView f = ComputeFieldOfView(p, k);
    EXPECT_NEAR(f.near_mm, 71, 1e-9);
    EXPECT_NEAR(f.far_mm, 242, 1e-9);
    EXPECT_NEAR(f.width_near_mm, 31, 1e-9);
    EXPECT_NEAR(f.width_far_mm, 83, 1e-9);
    EXPECT_EQ(p.cameras[k].width, 480);  // 480 samples along the line
    // The trapezoid's sides meet at O', on the laser axis but not at the laser origin O.
    EXPECT_NEAR(f.apex_P.x(), 0, 1e-9);
    EXPECT_NEAR(f.apex_P.z(), 71 - 15.5 * (242 - 71) / (41.5 - 15.5), 1e-9);
    EXPECT_GT(f.apex_P.norm(), 25);
    // Depth resolution: finer at near range than at far.
    EXPECT_NEAR(f.mm_per_px_near, 0.0998, 5e-4);
    EXPECT_NEAR(f.mm_per_px_far, 0.7154, 5e-4);
  }
}

TEST(ProbeTest, CamerasSitOnBothSidesOfTheSheet) {
  const Probe p = PaperProbe();
  const double y0 = p.cameras[0].X_PC.translation().y(), y1 = p.cameras[1].X_PC.translation().y();
  EXPECT_GT(y0, 10);
  EXPECT_LT(y1, -10);
  EXPECT_NEAR(y0, -y1, 1e-12);
}

TEST(ProbeTest, FrameRateDependsOnTheWindow) {
  const Probe p = PaperProbe();
  EXPECT_NEAR(p.timing.MaxFrameRate(640), 50, 0.01);
  EXPECT_NEAR(p.timing.MaxFrameRate(128), 150, 0.01);
  EXPECT_DOUBLE_EQ(p.timing.MaxFrameRate(16), 150);  // capped
  EXPECT_GT(p.timing.MaxFrameRate(320), 50);
  EXPECT_LT(p.timing.MaxFrameRate(320), 150);
}

TEST(ProbeTest, ProjectionAgreesWithOpenCv) {
  const Probe p = PaperProbe();
  for (const auto& c : p.cameras) {
    std::vector<cv::Point3d> pts;
    std::vector<Eigen::Vector2d> ours;
    for (double x : {-30.0, 0.0, 12.5, 35.0})
      for (double z : {80.0, 150.0, 230.0}) {
        const Vector3d p_P(x * z / 242, 0.3, z);
        pts.emplace_back(p_P.x(), p_P.y(), p_P.z());
        ours.push_back(c.Project(p_P));
      }
    const RigidTransform X_CP = c.X_PC.inverse();
    cv::Mat R, rvec, tvec, K;
    cv::eigen2cv(Eigen::Matrix3d(X_CP.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(X_CP.translation()), tvec);
    cv::eigen2cv(c.K(), K);
    std::vector<cv::Point2d> cv_px;
    cv::projectPoints(pts, rvec, tvec, K, cv::noArray(), cv_px);
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_NEAR(cv_px[i].x, ours[i].x(), 1e-9);
      EXPECT_NEAR(cv_px[i].y, ours[i].y(), 1e-9);
    }
  }
}

TEST(ProbeTest, PixelToPlaneInvertsProjection) {
  const Probe p = PaperProbe();
  const Vector3d q(12.3, 0, 173.2);
  for (int k = 0; k < 2; ++k) {
    const auto uv = p.cameras[k].Project(q);
    Vector3d back;
    ASSERT_TRUE(p.PixelToLaserPlane(k, uv.x(), uv.y(), &back));
    EXPECT_TRUE(test::CompareMatrices(back, q, 1e-9));
  }
}

TEST(ProbeTest, RowWindowCoversTheDepthBand) {
  const Probe p = PaperProbe();
  const auto rows = p.RowWindow(0, 140, 180, 0);
  const auto v140 = p.cameras[0].Project(Vector3d(0, 0, 140)).y();
  const auto v180 = p.cameras[0].Project(Vector3d(0, 0, 180)).y();
  EXPECT_LE(rows[0], std::min(v140, v180));
  EXPECT_GE(rows[1], std::max(v140, v180));
  EXPECT_LT(rows[1] - rows[0], 200);
  const auto full = p.RowWindow(0, 71, 242, 0);
  EXPECT_EQ(full[0], 0);
  EXPECT_EQ(full[1], 639);
}

Probe DistortedProbe() {
  return LoadProbe(LoadYamlFile(test::SourceDir() / "examples/probes/paper_probe_distorted.yaml"));
}

TEST(ProbeTest, DistortionProjectsLikeOpenCv) {
  const Probe p = DistortedProbe();
  for (const auto& c : p.cameras) {
    ASSERT_TRUE(c.distortion.Any());
    std::vector<cv::Point3d> pts;
    for (double x : {-40.0, -13.0, 0.0, 21.0, 44.0})
      for (double z : {75.0, 150.0, 240.0}) pts.emplace_back(x, 0.5 * x - 3, z);
    const RigidTransform X_CP = c.X_PC.inverse();
    cv::Mat R, rvec, tvec, K, dist(1, 5, CV_64F);
    cv::eigen2cv(Eigen::Matrix3d(X_CP.linear()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(X_CP.translation()), tvec);
    cv::eigen2cv(c.K(), K);
    for (int i = 0; i < 5; ++i) dist.at<double>(i) = c.distortion.Coefficients()[i];
    std::vector<cv::Point2d> cv_uv;
    cv::projectPoints(pts, rvec, tvec, K, dist, cv_uv);
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto uv = c.Project(Vector3d(pts[i].x, pts[i].y, pts[i].z));
      EXPECT_NEAR(uv.x(), cv_uv[i].x, 1e-9);
      EXPECT_NEAR(uv.y(), cv_uv[i].y, 1e-9);
    }
  }
}

TEST(ProbeTest, RaysUndistortExactlyOverTheWholeSensor) {
  const Probe p = DistortedProbe();
  const CameraModel& c = p.cameras[0];
  double worst = 0, corner_shift = 0;
  for (double u = -0.5; u <= c.width - 0.5; u += 23.9)
    for (double v = -0.5; v <= c.height - 0.5; v += 31.9) {
      const Vector3d d = c.RayCamera(u, v);
      ASSERT_TRUE(d.allFinite());
      const auto uv = c.ProjectCamera(d);
      worst = std::max(worst, (uv - Eigen::Vector2d(u, v)).norm());
      const Eigen::Vector2d pinhole(c.cx + c.fx * d.x() / d.z(), c.cy + c.fy * d.y() / d.z());
      corner_shift = std::max(corner_shift, (pinhole - uv).norm());
    }
  EXPECT_LT(worst, 1e-9);
  // The example lens moves the sensor's corners by a few pixels (docs/lens_distortion.md).
  EXPECT_GT(corner_shift, 2.5);
  EXPECT_LT(corner_shift, 5);
  std::cerr << "[ measured ] largest distortion shift on the sensor " << corner_shift << " px\n";
}

TEST(ProbeTest, TriangulationInvertsDistortedProjection) {
  const Probe p = DistortedProbe();
  for (int k = 0; k < 2; ++k)
    for (double x : {-30.0, 0.0, 35.0})
      for (double z : {80.0, 160.0, 235.0}) {
        const Vector3d q(x * z / 240, 0, z);
        const auto uv = p.cameras[k].Project(q);
        Vector3d back;
        ASSERT_TRUE(p.PixelToLaserPlane(k, uv.x(), uv.y(), &back));
        EXPECT_TRUE(test::CompareMatrices(back, q, 1e-9));
      }
}

TEST(ProbeTest, DistortionKeysAreChecked) {
  const Probe two =
      LoadProbe(LoadYamlString("distortion: [ { k1: -0.1 }, { k1: 0.05, p2: 0.001 } ]"));
  EXPECT_EQ(two.cameras[0].distortion.k1, -0.1);
  EXPECT_EQ(two.cameras[1].distortion.p2, 0.001);
  EXPECT_FALSE(LoadProbe(LoadYamlString("id: x")).cameras[0].distortion.Any());
  EXPECT_THROW(LoadProbe(LoadYamlString("distortion: { k1: 9 }")), Error);        // range
  EXPECT_THROW(LoadProbe(LoadYamlString("distortion: { k4: 0.1 }")), Error);      // unknown key
  EXPECT_THROW(LoadProbe(LoadYamlString("distortion: [ { k1: 0.1 } ]")), Error);  // one of two
  try {
    LoadProbe(LoadYamlString("distortion: { k1: -4 }"));  // folds over inside the sensor
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("folds over"), std::string::npos) << e.what();
  }
}

TEST(ProbeTest, IdentityNamesTheProbe) {
  const Probe a = PaperProbe(), b = DistortedProbe();
  EXPECT_NE(ProbeIdentity(a), ProbeIdentity(b));
  EXPECT_EQ(ProbeIdentity(a), ProbeIdentity(PaperProbe()));
  EXPECT_EQ(ProbeIdentity(LoadProbe(LoadYamlString("id: SN-0042"))), "SN-0042");
}

TEST(ProbeTest, ImpossibleDesignIsRefused) {
  EXPECT_THROW(LoadProbe(LoadYamlString("design: { near_mm: 100, far_mm: 90 }")), Error);
  EXPECT_THROW(LoadProbe(LoadYamlString("design: { depth_pixels: 4000, line_samples: 100 }")),
               Error);
  EXPECT_THROW(LoadProbe(LoadYamlString("lazer: {}")), Error);
}

}  // namespace
}  // namespace povscan
