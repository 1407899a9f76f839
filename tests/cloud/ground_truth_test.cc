#include "cloud/ground_truth.h"

#include <algorithm>
#include <cmath>

#include "cloud/triangulation.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using Eigen::Vector3d;

using test::PaperProbe;

// The probe looking straight down from height h: z_P = -z_W, x_P = x_W.
RigidTransform Down(double x, double h) {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  X.translation() = Vector3d(x, 0, h);
  return X;
}

TEST(GroundTruthTest, FlatPlateStripeIsTheProjectedLine) {
  const Probe p = PaperProbe();
  Workpiece w;
  w.parts.push_back(BoxSolid{{-100, -100, 0}, {100, 100, 10}});
  const RayCaster rc(w);
  const RigidTransform X_WP = Down(0, 160);  // plate top 150 mm from O
  const auto truth = TrueStripe(p, 0, X_WP, rc, 0, 639);
  int valid = 0;
  for (int u = 0; u < 480; ++u) {
    // The top face is valid; the bottom face, also on L_u, is hidden from the camera.
    ASSERT_EQ(truth[u].size(), 2u) << "column " << u;
    const TruthCrossing& t = truth[u][0];
    EXPECT_EQ(t.flag, TruthFlag::kValid);
    EXPECT_EQ(truth[u][1].flag, TruthFlag::kCameraOccluded);
    EXPECT_NEAR(truth[u][1].p_W.z(), 0, 1e-9);
    // The crossing lies on the plate top, on the laser plane, and projects to (u, v).
    EXPECT_NEAR(t.p_W.z(), 10, 1e-9);
    EXPECT_NEAR(t.p_W.y(), 0, 1e-6);
    const auto uv = p.cameras[0].Project(X_WP.inverse() * t.p_W);
    EXPECT_NEAR(uv.x(), u, 1e-6);
    EXPECT_NEAR(uv.y(), t.v, 1e-6);
    const Vector3d to_o = X_WP.translation() - t.p_W;
    EXPECT_NEAR(
        t.irradiance, to_o.normalized().z() * p.laser.reference_distance_mm / to_o.norm(), 1e-9);
    ++valid;
  }
  EXPECT_EQ(valid, 480);
}

TEST(GroundTruthTest, DistortedCameraStripeIsExact) {
  // With lens distortion a sensor column's rays form a curved surface, not a plane: the true
  // stripe must still project exactly to its column, and the undistorted triangulation of
  // (u, v) must land on the true surface point (what the extractor and PointErrors rely on).
  const Probe p =
      LoadProbe(LoadYamlFile(test::SourceDir() / "examples/probes/paper_probe_distorted.yaml"));
  Workpiece w;
  w.parts.push_back(BoxSolid{{-100, -100, 0}, {100, 100, 10}});
  w.parts.push_back(SphereSolid{{6, 0, 10}, 15});
  const RayCaster rc(w);
  const RigidTransform X_WP = Down(0, 170);
  for (int cam = 0; cam < 2; ++cam) {
    const auto truth = TrueStripe(p, cam, X_WP, rc, 0, 639);
    int valid = 0;
    double worst_u = 0, worst_v = 0, worst_mm = 0;
    for (int u = 0; u < 480; ++u)
      for (const auto& t : truth[u]) {
        if (t.flag != TruthFlag::kValid) continue;
        ++valid;
        EXPECT_NEAR(t.p_W.y(), 0, 1e-6);
        const auto uv = p.cameras[cam].Project(X_WP.inverse() * t.p_W);
        worst_u = std::max(worst_u, std::abs(uv.x() - u));
        worst_v = std::max(worst_v, std::abs(uv.y() - t.v));
        const auto q_P = TriangulatePixel(p, cam, u, t.v);
        ASSERT_TRUE(q_P.has_value());
        worst_mm = std::max(worst_mm, (X_WP * *q_P - t.p_W).norm());
      }
    EXPECT_GT(valid, 470) << "cam " << cam;  // nearly every column sees the plate or the sphere
    EXPECT_LT(worst_u, 1e-6) << "cam " << cam;
    EXPECT_LT(worst_v, 1e-6) << "cam " << cam;
    EXPECT_LT(worst_mm, 1e-6) << "cam " << cam;
  }
}

TEST(GroundTruthTest, FloorBehindTheWallIsNotMeasurable) {
  // Paper Fig. 3: O (and the cameras, which sit beside the sheet, not across it) are above the
  // high side; the floor just in front of the wall is hidden from both.
  const Probe p = PaperProbe();
  Workpiece w;
  w.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  w.parts.push_back(BoxSolid{{-20, -40, 10}, {60, 40, 50}});
  const RayCaster rc(w);
  const RigidTransform X_WP = Down(-7, 200);
  for (int cam = 0; cam < 2; ++cam) {
    const auto truth = TrueStripe(p, cam, X_WP, rc, 0, 639);
    int hidden = 0, floor_valid = 0, top_valid = 0, wall = 0, shared = 0;
    for (const auto& col : truth)
      for (const auto& t : col) {
        const bool floor = std::abs(t.p_W.z() - 10) < 1e-9;
        // The edge of the hidden strip: the ray from O = (-7, 200) over the wall top (-20, 50)
        // reaches the floor at x = -7 - 13 * 190 / 150 = -23.47.
        if (floor && t.p_W.x() > -23.3) {
          ++hidden;
          EXPECT_NE(t.flag, TruthFlag::kValid) << t.p_W.transpose();
          shared += t.p_W.x() > -20;  // the plate top under the block is not a surface
        }
        if (floor && t.p_W.x() < -23.7 && t.flag == TruthFlag::kValid) ++floor_valid;
        if (std::abs(t.p_W.z() - 50) < 1e-9 && t.flag == TruthFlag::kValid) ++top_valid;
        if (std::abs(t.p_W.x() + 20) < 1e-9) ++wall;
      }
    EXPECT_GT(hidden, 3) << "cam " << cam;
    EXPECT_EQ(shared, 0);
    EXPECT_GT(floor_valid, 50);
    EXPECT_GT(top_valid, 50);
    EXPECT_GT(wall, 0);  // the wall face is on the laser plane too
  }
}

TEST(GroundTruthTest, LaserShadowSeenByTheCamera) {
  // A thin post under O hides the floor next to it from the laser but not from the cameras:
  // the ray from O = (0, 160) past the post's top corner (1, 110) meets the floor at x = 3.
  const Probe p = PaperProbe();
  Workpiece w;
  w.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  w.parts.push_back(BoxSolid{{-1, -1, 10}, {1, 1, 110}});
  const RayCaster rc(w);
  const auto truth = TrueStripe(p, 0, Down(0, 160), rc, 0, 639);
  int shadowed = 0, valid_beyond = 0;
  for (const auto& col : truth)
    for (const auto& t : col) {
      if (std::abs(t.p_W.z() - 10) > 1e-9) continue;
      const double ax = std::abs(t.p_W.x());
      if (ax > 1.3 && ax < 2.7) {
        EXPECT_EQ(t.flag, TruthFlag::kLaserShadowed) << t.p_W.transpose();
        ++shadowed;
      }
      if (ax > 3.3) valid_beyond += t.flag == TruthFlag::kValid;
    }
  EXPECT_GT(shadowed, 4);
  EXPECT_GT(valid_beyond, 400);
}

TEST(GroundTruthTest, PointErrorsAlongTheRay) {
  const Probe p = PaperProbe();
  Workpiece w;
  w.parts.push_back(BoxSolid{{-100, -100, 0}, {100, 100, 10}});
  const RayCaster rc(w);
  const RigidTransform X_WP = Down(0, 160);
  const auto truth = TrueStripe(p, 1, X_WP, rc, 0, 639);
  image_proc::StripeProfile prof(480);
  for (int u = 0; u < 480; ++u) {
    prof[u].valid = true;
    prof[u].v = truth[u][0].v + (u == 100 ? 2.0 : 0.0);  // one sample 2 px off
  }
  PointCloud cloud;
  AddProfile(p, 1, X_WP, 0, prof, &cloud);
  const auto errors = PointErrors(cloud, p, {X_WP}, rc);
  ASSERT_EQ(errors.size(), 480u);
  const ErrorStats s = SummarizeErrors(errors);
  EXPECT_EQ(s.outliers, 1u);  // 2 px at 150 mm is about 0.7 mm
  EXPECT_GT(s.max_mm, 0.5);
  EXPECT_LT(s.p95_mm, 1e-6);
  const StripeComparison c = CompareStripe(prof, truth);
  EXPECT_EQ(c.matched, 480u);
  EXPECT_NEAR(c.RmsPx(), 2.0 / std::sqrt(480.0), 1e-6);
}

// The true stripe over the step block's edge, triangulated: only the points within a pixel's
// reach of a depth jump (the top's edge, the floor where the wall starts to hide it) are at a
// depth edge; a flat plate has none.
TEST(GroundTruthTest, DepthEdgesAreWhereTheNeighbouringPixelsJump) {
  const Probe p = PaperProbe();
  Workpiece step;
  step.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  step.parts.push_back(BoxSolid{{-20, -40, 10}, {60, 40, 50}});
  Workpiece plate;
  plate.parts.push_back(BoxSolid{{-100, -100, 0}, {100, 100, 10}});
  for (int cam = 0; cam < 2; ++cam) {
    const RayCaster rc(step);
    const RigidTransform X_WP = Down(-20, 200);
    const auto truth = TrueStripe(p, cam, X_WP, rc, 0, 639);
    image_proc::StripeProfile prof(480);
    for (int u = 0; u < 480; ++u)
      for (const auto& t : truth[u])
        if (t.flag == TruthFlag::kValid) prof[u] = {t.v, true, 1, 1};
    PointCloud cloud;
    AddProfile(p, cam, X_WP, 0, prof, &cloud);
    ASSERT_GT(cloud.size(), 400u);
    const auto edge = AtDepthEdges(cloud, p, {X_WP}, rc);
    int edges = 0, top_edge = 0;
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Vector3d& q = cloud[i].p_W;
      edges += edge[i];
      if (edge[i] && std::abs(q.z() - 50) < 1e-6 && std::abs(q.x() + 20) < 0.5) ++top_edge;
      // Away from x = -20 on the top, and on the floor beyond the hidden strip, nothing jumps
      // within a pixel (0.1 mm along the line here).
      if (std::abs(q.z() - 50) < 1e-6 && q.x() > -18) EXPECT_FALSE(edge[i]) << q.transpose();
      if (std::abs(q.z() - 10) < 1e-6 && q.x() < -30) EXPECT_FALSE(edge[i]) << q.transpose();
    }
    EXPECT_GE(top_edge, 1) << "cam " << cam;
    EXPECT_LE(edges, 12) << "cam " << cam;
    const RayCaster flat(plate);
    const RigidTransform X_flat = Down(0, 160);
    const auto flat_truth = TrueStripe(p, cam, X_flat, flat, 0, 639);
    for (int u = 0; u < 480; ++u) prof[u] = {flat_truth[u][0].v, true, 1, 1};
    PointCloud flat_cloud;
    AddProfile(p, cam, X_flat, 0, prof, &flat_cloud);
    const auto flat_edge = AtDepthEdges(flat_cloud, p, {X_flat}, flat);
    EXPECT_EQ(std::count(flat_edge.begin(), flat_edge.end(), true), 0) << "cam " << cam;
  }
}

TEST(GroundTruthTest, ComparisonCountsFalseDetectionsAndMisses) {
  std::vector<std::vector<TruthCrossing>> truth(4);
  truth[0].push_back({10.0, TruthFlag::kValid, Vector3d::Zero(), 1});
  truth[1].push_back({10.0, TruthFlag::kLaserShadowed, Vector3d::Zero(), 1});
  truth[3].push_back({10.0, TruthFlag::kValid, Vector3d::Zero(), 1});
  image_proc::StripeProfile prof(4);
  prof[0] = {10.1, true, 1, 1};
  prof[1] = {10.0, true, 1, 1};  // a stripe in a shadow: false
  prof[2] = {5.0, true, 1, 1};   // no surface there at all: false
  const StripeComparison c = CompareStripe(prof, truth);
  EXPECT_EQ(c.truth_valid, 2u);
  EXPECT_EQ(c.truth_unmeasurable, 1u);
  EXPECT_EQ(c.matched, 1u);
  EXPECT_EQ(c.false_detections, 2u);
  EXPECT_EQ(c.missed, 1u);
  EXPECT_NEAR(c.BiasPx(), 0.1, 1e-12);
}

}  // namespace
}  // namespace povscan::cloud
