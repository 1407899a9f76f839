// The expected ghosts of the truth (cloud/ghost_truth.h) on the mirror wall of
// MaterialsRenderTest.MirrorWallShowsTheStripeAsAGhost, where each has a closed form: a lit floor
// point f seen in a plane mirror appears where f's mirror image across the wall projects.

#include "cloud/ghost_truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "cloud/ground_truth.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using Eigen::Vector3d;

RigidTransform ProbePose() {
  RigidTransform X_WP = RigidTransform::Identity();
  X_WP.linear() = Vector3d(1, -1, -1).asDiagonal();  // looking down
  X_WP.translation() = Vector3d(3, 1, 170);
  return X_WP;
}

// A box given in the probe frame P ([lo, hi] per axis), placed in the world by X_WP.
MeshSolid ProbeFrameBox(const RigidTransform& X_WP, const Vector3d& lo, const Vector3d& hi) {
  return MakeBoxMesh(X_WP * lo, X_WP.linear() * Eigen::Matrix3d(Vector3d(hi - lo).asDiagonal()));
}

// A floor 150 mm from O and a wall along the laser line `d` mm beside the sheet, on the side
// away from camera 0, its face (y_P = wall_y) towards the sheet; the wall mirrors `reflection`.
struct MirrorScene {
  Probe probe = test::PaperProbe();
  RigidTransform X_WP = ProbePose();
  double d{5};
  double wall_y{0};
  Workpiece workpiece;

  explicit MirrorScene(double reflection) {
    const double side = probe.cameras[0].X_PC.translation().y() > 0 ? -1 : 1;
    wall_y = side * d;
    workpiece.parts = {ProbeFrameBox(X_WP, {-150, -150, 150}, {150, 150, 170}),
                       side < 0 ? ProbeFrameBox(X_WP, {-150, -d - 10, 130}, {150, -d, 150})
                                : ProbeFrameBox(X_WP, {-150, d, 130}, {150, d + 10, 150})};
    workpiece.materials = {Material{}, Material{}};
    workpiece.materials[1].reflection = reflection;
  }
};

// Checks every column's ghost of camera 0 in `s` against the closed form; returns the worst row
// error in px and counts the columns with a ghost.
double CheckGhostsAgainstMirrorImages(const MirrorScene& s, int* columns_out);

TEST(GhostTruthTest, GhostRowsAreTheLitPointsMirrorImagesProjected) {
  const MirrorScene s(0.5);
  int columns = 0;
  const double worst_px = CheckGhostsAgainstMirrorImages(s, &columns);
  // The wall spans the whole view and the fan: every column sees the ghost.
  EXPECT_EQ(columns, s.probe.cameras[0].width);
  EXPECT_LT(worst_px, 1e-9);
  std::cout << columns << " columns with a ghost, worst row error " << worst_px << " px\n";
}

// With lens distortion a sensor column images a curve of the laser plane, and the ghost's row is
// still where the mirror image projects through the distorted model (cv::projectPoints's).
TEST(GhostTruthTest, GhostRowsFollowTheLensDistortion) {
  MirrorScene s(0.5);
  LensDistortion& d = s.probe.cameras[0].distortion;
  d.k1 = -0.3;
  d.k2 = 0.1;
  d.p1 = 0.001;
  d.p2 = -0.0015;
  int columns = 0;
  const double worst_px = CheckGhostsAgainstMirrorImages(s, &columns);
  EXPECT_GT(columns, s.probe.cameras[0].width * 9 / 10);
  EXPECT_LT(worst_px, 1e-6);
  // Not vacuous: the pinhole model would put these ghosts' mirror images pixels away.
  const RayCaster truth(s.workpiece);
  const RigidTransform X_PW = s.X_WP.inverse();
  CameraModel pinhole = s.probe.cameras[0];
  pinhole.distortion = LensDistortion{};
  double moved = 0;
  for (const auto& column : ExpectedGhosts(s.probe, 0, s.X_WP, s.workpiece, truth, 0, -1))
    for (const GhostCrossing& g : column) {
      const Vector3d f_P = X_PW * g.p_W;
      const Vector3d image_P(f_P.x(), 2 * s.wall_y - f_P.y(), f_P.z());
      moved =
          std::max(moved, (pinhole.Project(image_P) - s.probe.cameras[0].Project(image_P)).norm());
    }
  EXPECT_GT(moved, 1.0);
  std::cout << columns << " columns, worst row error " << worst_px << " px; the pinhole model "
            << "would move a ghost by up to " << moved << " px\n";
}

double CheckGhostsAgainstMirrorImages(const MirrorScene& s, int* columns_out) {
  const RayCaster truth(s.workpiece);
  const auto ghosts = ExpectedGhosts(s.probe, 0, s.X_WP, s.workpiece, truth, 0, -1);
  const CameraModel& cam = s.probe.cameras[0];
  EXPECT_EQ(ghosts.size(), static_cast<size_t>(cam.width));
  if (ghosts.size() != static_cast<size_t>(cam.width)) return 1e9;
  const RigidTransform X_PW = s.X_WP.inverse();
  const double tan_fan = std::tan(DegToRad(s.probe.laser.fan_half_angle_deg));
  int columns = 0;
  double worst_px = 0;
  for (int u = 0; u < cam.width; ++u) {
    if (ghosts[u].empty()) continue;
    ++columns;
    EXPECT_EQ(ghosts[u].size(), 1u) << "one plane mirror, one ghost per column: u = " << u;
    const GhostCrossing& g = ghosts[u][0];
    const Vector3d f_P = X_PW * g.p_W, m_P = X_PW * g.mirror_W;
    EXPECT_NEAR(f_P.y(), 0, 1e-6) << "the lit point lies in the laser plane";
    EXPECT_NEAR(f_P.z(), 150, 1e-9) << "on the floor";
    EXPECT_LE(std::abs(f_P.x()), f_P.z() * tan_fan + 1e-9) << "inside the fan";
    EXPECT_NEAR(m_P.y(), s.wall_y, 1e-9) << "the pixel ray meets the wall's face";
    EXPECT_EQ(g.mirror_part, 1);
    const Vector3d image_P(f_P.x(), 2 * s.wall_y - f_P.y(), f_P.z());
    const Eigen::Vector2d uv = cam.Project(image_P);
    EXPECT_NEAR(uv.x(), u, 1e-6);
    worst_px = std::max(worst_px, std::abs(uv.y() - g.v));
    // reflection x cos(incidence) x reference distance / r, r >= 150: at most 0.5.
    EXPECT_GT(g.strength, 0);
    EXPECT_LE(g.strength, 0.5);
  }
  *columns_out = columns;
  return worst_px;
}

TEST(GhostTruthTest, ADiffuseWallHasNoGhost) {
  MirrorScene s(0);
  // A mirror elsewhere, out of the camera's view, so that the workpiece reflects.
  s.workpiece.parts.push_back(ProbeFrameBox(s.X_WP, {400, 400, 150}, {410, 410, 160}));
  s.workpiece.materials.push_back(Material{});
  s.workpiece.materials.back().reflection = 0.9;
  ASSERT_TRUE(s.workpiece.Reflects());
  const RayCaster truth(s.workpiece);
  for (const auto& column : ExpectedGhosts(s.probe, 0, s.X_WP, s.workpiece, truth, 0, -1))
    EXPECT_TRUE(column.empty());
}

TEST(GhostTruthTest, OnlyPointsTheSheetLightsShowAGhost) {
  MirrorScene s(0.5);
  // A 5 degree fan lights the floor for |x_P| <= 150 tan 5 = 13.1 mm only.
  s.probe.laser.fan_half_angle_deg = 5;
  const double x_fan = 150 * std::tan(DegToRad(5));
  // A bar in the sheet 100-101 mm from O, x_P in [0, 6], shadows the floor for x_P in
  // [0, 6 * 150 / 101] = [0, 8.9] mm.
  s.workpiece.parts.push_back(ProbeFrameBox(s.X_WP, {0, -0.5, 100}, {6, 0.5, 101}));
  s.workpiece.materials.push_back(Material{});
  const RayCaster truth(s.workpiece);
  const auto ghosts = ExpectedGhosts(s.probe, 0, s.X_WP, s.workpiece, truth, 0, -1);
  const CameraModel& cam = s.probe.cameras[0];
  const RigidTransform X_PW = s.X_WP.inverse();
  // The columns of the fan's two ends seen in the mirror.
  const double u_a = cam.Project(Vector3d(-x_fan, 2 * s.wall_y, 150)).x();
  const double u_b = cam.Project(Vector3d(x_fan, 2 * s.wall_y, 150)).x();
  int lit_left = 0, lit_right = 0;
  for (int u = 0; u < cam.width; ++u) {
    for (const GhostCrossing& g : ghosts[u]) {
      const double x = (X_PW * g.p_W).x();
      EXPECT_LE(std::abs(x), x_fan + 1e-9) << "u = " << u;
      EXPECT_FALSE(x > 1e-6 && x < 8.9) << "a shadowed point shows a ghost: x = " << x;
      lit_left += x < 0;
      lit_right += x > 8.95;
    }
    if (u < std::min(u_a, u_b) - 1 || u > std::max(u_a, u_b) + 1) {
      EXPECT_TRUE(ghosts[u].empty()) << "outside the fan: u = " << u;
    }
  }
  EXPECT_GT(lit_left, 10);
  EXPECT_GT(lit_right, 5);
}

TEST(GhostTruthTest, CompareStripeNamesDetectionsOfTheGhost) {
  const MirrorScene s(0.5);
  const RayCaster truth(s.workpiece);
  const int height = s.probe.cameras[0].height;
  const auto stripe = TrueStripe(s.probe, 0, s.X_WP, truth, 0, height - 1);
  const auto ghosts = ExpectedGhosts(s.probe, 0, s.X_WP, s.workpiece, truth, 0, height - 1);
  image_proc::StripeProfile at_ghost(stripe.size()), at_stripe(stripe.size());
  size_t ghost_columns = 0, ghost_and_valid = 0;
  for (size_t u = 0; u < stripe.size(); ++u) {
    for (const TruthCrossing& t : stripe[u])
      if (t.flag == TruthFlag::kValid) at_stripe[u] = {t.v, true, 1, 1};
    if (ghosts[u].empty()) continue;
    ++ghost_columns;
    ghost_and_valid += at_stripe[u].valid;
    at_ghost[u] = {ghosts[u][0].v + 0.4, true, 1, 1};  // an extractor 0.4 px off the ghost
  }
  ASSERT_GT(ghost_and_valid, 0u);
  const StripeComparison g = CompareStripe(at_ghost, stripe, 2.0, &ghosts);
  EXPECT_EQ(g.ghost_columns, ghost_columns);
  EXPECT_EQ(g.ghost_detections, ghost_columns);
  EXPECT_EQ(g.wrong + g.false_detections, ghost_columns);
  EXPECT_EQ(g.wrong, ghost_and_valid);
  EXPECT_EQ(g.matched, 0u);
  const StripeComparison t = CompareStripe(at_stripe, stripe, 2.0, &ghosts);
  EXPECT_EQ(t.ghost_detections, 0u);
  EXPECT_EQ(t.matched, t.truth_valid);
  // Without ghosts the same profile's detections are only false or wrong.
  EXPECT_EQ(CompareStripe(at_ghost, stripe).ghost_detections, 0u);
}

}  // namespace
}  // namespace povscan::cloud
