// The expected error of a point from its view's geometry (cloud/view_error.h): mm per sensor row
// as the probe's depth resolution, and the peak and incidence factors; the sheet's image width on
// a face-on surface, and what a stripe's width says of the error along its camera ray.

#include "cloud/view_error.h"

#include <gmock/gmock.h>

#include <array>
#include <cmath>

#include "core/yaml_reader.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using Eigen::Vector3d;

TEST(ViewErrorTest, MillimetresPerRowIsTheDepthResolution) {
  // povscan probe-info: 0.100 mm/px at near range (row 0), 0.715 mm/px at far range (row 639);
  // the centre column moves along z_P only.
  const Probe probe = test::PaperProbe();
  EXPECT_NEAR(MillimetresPerRow(probe, 0, 239.5, 0.5), 0.100, 0.003);
  EXPECT_NEAR(MillimetresPerRow(probe, 0, 239.5, 638.5), 0.715, 0.01);
  // Growing as range squared over baseline times focal length (Blais 2004): between the ends
  // the ratio is (242 / 71)^2 = 11.6 to first order; exactly it is 7.2 (the rows are not
  // equally spaced in depth, and the camera is tilted): it only has to grow monotonically.
  double previous = 0;
  for (double v = 0.5; v < 639; v += 40) {
    const double m = MillimetresPerRow(probe, 1, 239.5, v);
    EXPECT_GT(m, previous) << v;
    previous = m;
  }
}

TEST(ViewErrorTest, PeakAndIncidenceScaleTheError) {
  const Probe probe = test::PaperProbe();
  CloudPoint q;
  q.p_W = {0, 0, 0};
  q.camera = 0;
  q.column = 240;
  q.row = 320;
  q.intensity = 0.5f;
  const Vector3d up(0, 0, 1);
  const double e = ExpectedPointError(probe, q, {0, 0, 150}, up);
  EXPECT_NEAR(e, MillimetresPerRow(probe, 0, 240, 320) / 0.5, 1e-12);
  // The normal's sign does not matter; 60 degrees of incidence doubles the error.
  EXPECT_DOUBLE_EQ(ExpectedPointError(probe, q, {0, 0, 150}, -up), e);
  const double r = 150;
  EXPECT_NEAR(ExpectedPointError(probe, q, {r * std::sin(M_PI / 3), 0, r * 0.5}, up), 2 * e, 1e-9);
  q.intensity = 0.25f;  // half the peak: twice the error
  EXPECT_NEAR(ExpectedPointError(probe, q, {0, 0, 150}, up), 2 * e, 1e-12);
}

// Where camera `cam`'s ray through (u, v) meets the plane through q of normal n (probe frame).
Vector3d OnPlane(
    const Probe& probe, int cam, double u, double v, const Vector3d& q, const Vector3d& n) {
  const CameraModel& c = probe.cameras.at(cam);
  const Vector3d o = c.X_PC.translation();
  const Vector3d dir = c.X_PC.linear() * c.RayCamera(u, v);
  return o + dir * ((q - o).dot(n) / dir.dot(n));
}

// The sigma (rows) of the sheet's lit band on the plane through the sheet point of (u, v) with
// normal n, from the band itself: the distance from the sheet's centre plane of the surface
// points that rows v -+ h see, against the row.
double BandSigma(const Probe& probe, int cam, double u, double v, const Vector3d& n) {
  Vector3d q;
  EXPECT_TRUE(probe.PixelToLaserPlane(cam, u, v, &q));
  constexpr double h = 1e-3;
  const double d0 = probe.laser_plane_P.signedDistance(OnPlane(probe, cam, u, v - h, q, n));
  const double d1 = probe.laser_plane_P.signedDistance(OnPlane(probe, cam, u, v + h, q, n));
  return probe.laser.stripe_sigma_mm / std::abs((d1 - d0) / (2 * h));
}

Probe DistortedProbe() {
  return LoadProbe(LoadYamlFile(test::SourceDir() / "examples/probes/paper_probe_distorted.yaml"));
}

TEST(ViewErrorTest, FaceOnStripeSigmaIsTheSheetsBandOnASurfaceSquareToTheProbe) {
  for (const Probe& probe : {test::PaperProbe(), DistortedProbe()})
    for (int cam = 0; cam < 2; ++cam)
      for (double u : {10.0, 239.5, 470.0})
        for (double v : {5.0, 320.0, 630.0}) {
          const double s = FaceOnStripeSigma(probe, cam, u, v);
          EXPECT_NEAR(s, BandSigma(probe, cam, u, v, Vector3d::UnitZ()), 1e-4 * s) << u << " " << v;
        }
  // Roughly, at the near limit: the centre row's ray, 93.6 mm long, meets the plane at
  // asin(72.6 / 93.6) and one row (1 / f rad) moves its hit 93.6 / 1414 / 0.776 = 0.085 mm
  // across the sheet: 0.2 / 0.085 = 2.3 px (the camera's tilt makes it 2.46). At the far
  // limit: 1.2 px.
  const Probe probe = test::PaperProbe();
  EXPECT_NEAR(FaceOnStripeSigma(probe, 0, 239.5, 0), 2.46, 0.01);
  EXPECT_NEAR(FaceOnStripeSigma(probe, 0, 239.5, 639), 1.2, 0.1);
}

TEST(ViewErrorTest, FaceOnStripeSigmaFollowsATiltedAndOffsetLaserPlane) {
  // A calibrated probe's plane is an estimate, not y_P = 0: tilted 3 degrees about x_P and 2
  // about z_P, 1.5 mm off. The band on a plane square to z_P still gives the face-on sigma.
  Probe probe = test::PaperProbe();
  const Vector3d n = (Eigen::AngleAxisd(3 * M_PI / 180, Vector3d::UnitX()) *
                      Eigen::AngleAxisd(2 * M_PI / 180, Vector3d::UnitZ()) * Vector3d::UnitY());
  probe.laser_plane_P = Eigen::Hyperplane<double, 3>(n, -1.5);
  for (int cam = 0; cam < 2; ++cam)
    for (double u : {10.0, 239.5, 470.0})
      for (double v : {5.0, 320.0, 630.0}) {
        const double s = FaceOnStripeSigma(probe, cam, u, v);
        EXPECT_NEAR(s, BandSigma(probe, cam, u, v, Vector3d::UnitZ()), 1e-4 * s) << u << " " << v;
      }
}

TEST(ViewErrorTest, AStripesWidthMeasuresItsErrorAlongTheCameraRay) {
  // On a plane of any tilt, one row of stripe error moves the triangulated point along its
  // camera ray to the surface by sigma_s / (|n_s . r| sigma_v): face-on sigma over the band's
  // sigma times the face-on cost. Planes tilted about x_P (the laser line) and y_P.
  const Probe probe = test::PaperProbe();
  const int cam = 0;
  for (double v : {40.0, 320.0, 600.0})
    for (double tilt_x : {-50.0, -20.0, 0.0, 30.0, 60.0})
      for (double tilt_y : {0.0, 35.0}) {
        const double u = 200;
        const Vector3d n = Eigen::AngleAxisd(tilt_y * M_PI / 180, Vector3d::UnitY()) *
                           Eigen::AngleAxisd(tilt_x * M_PI / 180, Vector3d::UnitX()) *
                           Vector3d::UnitZ();
        Vector3d q, p;
        ASSERT_TRUE(probe.PixelToLaserPlane(cam, u, v, &q));
        constexpr double h = 1e-3;
        ASSERT_TRUE(probe.PixelToLaserPlane(cam, u, v + h, &p));
        const double along_ray = (p - OnPlane(probe, cam, u, v + h, q, n)).norm() / h;
        const double face_on = (OnPlane(probe, cam, u, v + h, q, Vector3d::UnitZ()) - p).norm() / h;
        const double ratio = FaceOnStripeSigma(probe, cam, u, v) / BandSigma(probe, cam, u, v, n);
        EXPECT_NEAR(along_ray, ratio * face_on, 2e-3 * along_ray)
            << "row " << v << " tilt " << tilt_x << " " << tilt_y;
      }
}

TEST(ViewErrorTest, AtTwiceTheFaceOnCostTheCameraMeetsTheSurfaceAt71To78Degrees) {
  // The foreshortening check's default (image_proc::StripeQualityParams::max_foreshortening):
  // a plane through the centre column's sheet point, tilted about x_P away from camera 0 until
  // its band is half the face-on sigma. Camera 0 then meets it at 71-78 degrees from the near
  // to the far limit, camera 1 (across the sheet) at 8-50.
  const Probe probe = test::PaperProbe();
  const double u = 239.5;
  const std::array<std::array<double, 3>, 3> expected = {
      {{0, 70.7, 7.5}, {320, 71.6, 18.9}, {639, 77.7, 50.4}}};  // row, camera 0's, camera 1's
  for (const auto& row : expected) {
    const double v = row[0], cam0 = row[1], cam1 = row[2];  // clang 14 lambdas take no bindings
    Vector3d q;
    ASSERT_TRUE(probe.PixelToLaserPlane(0, u, v, &q));
    auto normal = [](double deg) {  // towards the probe
      return Vector3d(
          -(Eigen::AngleAxisd(-deg * M_PI / 180, Vector3d::UnitX()) * Vector3d::UnitZ()));
    };
    auto ratio = [&](double deg) {
      return FaceOnStripeSigma(probe, 0, u, v) / BandSigma(probe, 0, u, v, normal(deg));
    };
    double lo = 0, hi = 89;  // ratio(lo) < 2 <= ratio(hi) while camera 0 still sees the plane
    while ((probe.cameras[0].X_PC.translation() - q).dot(normal(hi)) <= 0) hi -= 1;
    ASSERT_GE(ratio(hi), 2) << v;
    for (int i = 0; i < 60; ++i) (ratio(0.5 * (lo + hi)) < 2 ? lo : hi) = 0.5 * (lo + hi);
    auto incidence = [&](int cam) {
      const Vector3d to_camera = (probe.cameras[cam].X_PC.translation() - q).normalized();
      return std::acos(to_camera.dot(normal(hi))) * 180 / M_PI;
    };
    EXPECT_NEAR(incidence(0), cam0, 0.2) << v;
    EXPECT_NEAR(incidence(1), cam1, 0.2) << v;
  }
}

TEST(ViewErrorTest, TheImageHoldsFaceOnStripeSigmaOfEveryPixel) {
  const Probe probe = DistortedProbe();
  const cv::Mat m = FaceOnStripeSigmaImage(probe, 1);
  ASSERT_EQ(m.rows, 640);
  ASSERT_EQ(m.cols, 480);
  ASSERT_EQ(m.type(), CV_32FC1);
  for (int u : {0, 123, 479})
    for (int v : {0, 321, 639})
      EXPECT_NEAR(m.at<float>(v, u), FaceOnStripeSigma(probe, 1, u, v), 1e-5) << u << " " << v;
}

}  // namespace
}  // namespace povscan::cloud
