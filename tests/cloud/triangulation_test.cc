#include "cloud/triangulation.h"

#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using Eigen::Vector3d;

using test::PaperProbe;

TEST(TriangulationTest, PixelOfALaserPlanePointTriangulatesBack) {
  const Probe p = PaperProbe();
  for (int cam = 0; cam < 2; ++cam)
    for (double z : {75.0, 150.0, 240.0})
      for (double x : {-10.0, 0.0, 12.0}) {
        const Vector3d q(x, 0, z);
        const auto uv = p.cameras[cam].Project(q);
        const auto back = TriangulatePixel(p, cam, uv.x(), uv.y());
        ASSERT_TRUE(back);
        EXPECT_TRUE(test::CompareMatrices(*back, q, 1e-9));
      }
}

TEST(TriangulationTest, OutsideTheRangeIsRejected) {
  const Probe p = PaperProbe();
  const auto uv = p.cameras[0].Project(Vector3d(0, 0, 60));  // nearer than 71 mm
  EXPECT_FALSE(TriangulatePixel(p, 0, uv.x(), uv.y()));
}

TEST(TriangulationTest, ProfileGoesToTheWorldThroughThePose) {
  const Probe p = PaperProbe();
  const RigidTransform X_WP = ToTransform({100, 50, 300, 0, 180, 0});
  image_proc::StripeProfile prof(480);
  const Vector3d q_P(5, 0, 160);
  const auto uv = p.cameras[1].Project(q_P);
  const int u = static_cast<int>(std::round(uv.x()));
  // Put the sample on column u at the row where the laser-plane point at that column lies.
  Vector3d on_col;
  for (double v = 0; v < 640; v += 0.01) {
    if (p.PixelToLaserPlane(1, u, v, &on_col) && on_col.z() >= 160) {
      prof[u].v = v;
      prof[u].valid = true;
      prof[u].peak = 0.5;
      break;
    }
  }
  PointCloud cloud;
  EXPECT_EQ(AddProfile(p, 1, X_WP, 7, prof, &cloud), 1);
  ASSERT_EQ(cloud.size(), 1u);
  EXPECT_EQ(cloud[0].frame, 7u);
  EXPECT_EQ(cloud[0].camera, 1);
  EXPECT_EQ(cloud[0].column, u);
  // Probe z points down (pitch 180): p_W.z = 300 - z_P.
  EXPECT_NEAR(cloud[0].p_W.z(), 300 - on_col.z(), 1e-9);
  EXPECT_NEAR((X_WP.inverse() * cloud[0].p_W).y(), 0, 1e-9);  // on the laser plane
}

}  // namespace
}  // namespace povscan::cloud
