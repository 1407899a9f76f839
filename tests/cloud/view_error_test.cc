// The expected error of a point from its view's geometry (cloud/view_error.h): mm per sensor row
// as the probe's depth resolution, and the peak and incidence factors.

#include "cloud/view_error.h"

#include <gmock/gmock.h>

#include <cmath>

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

}  // namespace
}  // namespace povscan::cloud
