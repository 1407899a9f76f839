// Stage 2's profile mesh (#18 s.4): a range image of a drafted ridge, cast from a laser origin
// beside it, keeps the slope of the flank it saw, leaves its shadow open, and does not join
// frames that are not consecutive; the workpiece puts the lowered height map behind it.

#include "planner/profile_mesh.h"

#include <gmock/gmock.h>

#include <cmath>

#include "core/error.h"
#include "core/ray_caster.h"
#include "planner/adaptive.h"

namespace povscan::planner {
namespace {

using Eigen::Vector3d;

constexpr double kTop = 20, kTopHalf = 10;
const double kFlankDeg = 80;
const double kBaseHalf = kTopHalf + kTop / std::tan(kFlankDeg * M_PI / 180);

// A floor (z <= 0) and a ridge along x whose flanks rise at 80 deg from |y| = kBaseHalf to the
// top at |y| = 10, z = 20.
Workpiece Ridge() {
  MeshSolid m;
  m.source = "ridge";
  for (double x : {-40.0, 40.0}) {
    m.vertices.emplace_back(x, -kBaseHalf, 0);
    m.vertices.emplace_back(x, -kTopHalf, kTop);
    m.vertices.emplace_back(x, kTopHalf, kTop);
    m.vertices.emplace_back(x, kBaseHalf, 0);
  }
  for (int i = 0; i < 3; ++i) {  // the three faces above the floor, each two triangles
    m.triangles.emplace_back(i, i + 1, i + 5);
    m.triangles.emplace_back(i, i + 5, i + 4);
  }
  m.triangles.emplace_back(0, 3, 2);  // the ends and the bottom close it
  m.triangles.emplace_back(0, 2, 1);
  m.triangles.emplace_back(4, 5, 6);
  m.triangles.emplace_back(4, 6, 7);
  m.triangles.emplace_back(0, 4, 7);
  m.triangles.emplace_back(0, 7, 3);
  return Workpiece{0.6, {BoxSolid{{-50, -50, -10}, {50, 50, 0}}, m}, {}};
}

// One camera's range image of the ridge: frames 1 mm apart along x (those in `skip` left out),
// each a fan of rays in the plane x = frame from O = (x, -40, 150), one column per ray.
ProfilePass Scan(const RayCaster& truth, cloud::PointCloud* cloud, int skip = -1) {
  ProfilePass pass{cloud, {}};
  for (int f = 0; f <= 20; ++f) {
    const Vector3d O(f - 10.0, -40, 150);
    pass.origins.push_back(O);
    if (f == skip) continue;
    for (int r = 0; r < 600; ++r) {
      const double y = -30 + 60.0 * r / 599;  // where the ray meets z = 0
      const auto hit = truth.Cast(O, (Vector3d(O.x(), y, 0) - O).normalized());
      if (hit) cloud->push_back({hit->p_W, static_cast<uint32_t>(f), 0, static_cast<uint16_t>(r)});
    }
  }
  return pass;
}

TEST(ProfileMeshTest, KeepsTheFlankItSawAndLeavesItsShadowOpen) {
  const RayCaster truth(Ridge());
  cloud::PointCloud cloud;
  const MeshSolid mesh = ProfileMesh({Scan(truth, &cloud)}, ProfileViewLimitDeg(80));
  ASSERT_FALSE(mesh.triangles.empty());
  const RayCaster model(Workpiece{0.6, {mesh}, {}});
  const Vector3d down(0, 0, -1);
  // The flank facing O keeps its slope (a height map makes it a flat step).
  const Vector3d flank_n = Vector3d(0, -kTop, kBaseHalf - kTopHalf).normalized();
  for (double y : {-13.0, -12.0, -11.0}) {
    const auto hit = model.Cast(Vector3d(0.3, y, 100), down);
    const auto exact = truth.Cast(Vector3d(0.3, y, 100), down);
    ASSERT_TRUE(hit && exact) << y;
    EXPECT_NEAR(hit->p_W.z(), exact->p_W.z(), 0.1) << y;
    EXPECT_GT(std::abs(hit->n_W.dot(flank_n)), std::cos(2 * M_PI / 180)) << y;
  }
  // The top and the lit floor, where they are.
  for (double y : {-25.0, -5.0, 0.0, 5.0, 25.0}) {
    const auto hit = model.Cast(Vector3d(0.3, y, 100), down);
    ASSERT_TRUE(hit) << y;
    EXPECT_NEAR(hit->p_W.z(), truth.Cast(Vector3d(0.3, y, 100), down)->p_W.z(), 1e-6) << y;
    EXPECT_GT(std::abs(hit->n_W.z()), 1 - 1e-9) << y;
  }
  // Behind the ridge, from the far top edge (y = 10) to where the grazing ray meets the floor
  // (y = 10 + 20 x 50 / 130 = 17.7), the sheet lit nothing: the triangles that would span it
  // contain the grazing ray and are dropped, so the mesh leaves the shadow open.
  for (double y : {11.0, 13.0, 15.0, 17.0})
    EXPECT_FALSE(model.Cast(Vector3d(0.3, y, 100), down)) << y;
}

TEST(ProfileMeshTest, JoinsOnlyConsecutiveFramesOfOneCamera) {
  const RayCaster truth(Ridge());
  cloud::PointCloud cloud;
  const MeshSolid mesh = ProfileMesh({Scan(truth, &cloud, 10)}, ProfileViewLimitDeg(80));
  const RayCaster model(Workpiece{0.6, {mesh}, {}});
  const Vector3d down(0, 0, -1);
  EXPECT_TRUE(model.Cast(Vector3d(-1.5, 0, 100), down));   // frames 8 and 9
  EXPECT_FALSE(model.Cast(Vector3d(-0.5, 0, 100), down));  // frame 10 (x = 0) is missing
  EXPECT_FALSE(model.Cast(Vector3d(0.5, 0, 100), down));
  EXPECT_TRUE(model.Cast(Vector3d(1.5, 0, 100), down));
  // The same samples as another camera's: no triangle joins the two cameras' profiles.
  cloud::PointCloud two = cloud;
  for (auto& q : two)
    if (q.frame % 2) q.camera = 1;
  EXPECT_TRUE(ProfileMesh({ProfilePass{&two, Scan(truth, &cloud).origins}}, ProfileViewLimitDeg(80))
                  .triangles.empty());
}

TEST(ProfileMeshTest, Stage2WorkpieceIsTheHeightMapOrTheProfilesBeforeABackstopBelowThem) {
  const RayCaster truth(Ridge());
  cloud::PointCloud cloud;
  const ProfilePass pass = Scan(truth, &cloud);
  // Stage 1's grid is coarser along its passes (x here) than across.
  const Grid g = Grid::Over({-10, -30}, {10, 30}, {4, 1});
  const HeightMap highest = BuildHeightMap(cloud, g);
  const double view = ProfileViewLimitDeg(80);
  auto expect_height_map = [&](const Workpiece& w) {
    ASSERT_EQ(w.parts.size(), 1u);
    const MeshSolid& only = std::get<MeshSolid>(w.parts[0]);
    const MeshSolid expected = highest.ToMesh(-20);
    EXPECT_EQ(only.vertices, expected.vertices);
    EXPECT_EQ(only.triangles, expected.triangles);
  };
  expect_height_map(Stage2Workpiece(Stage2Model::kHeightMap, highest, cloud, {pass}, view, -20));
  // One frame alone has no triangle: the height map stands in.
  cloud::PointCloud one;
  for (const auto& q : cloud)
    if (q.frame == 3) one.push_back(q);
  expect_height_map(Stage2Workpiece(
      Stage2Model::kProfileMesh, highest, one, {ProfilePass{&one, pass.origins}}, view, -20));

  const Workpiece w = Stage2Workpiece(Stage2Model::kProfileMesh, highest, cloud, {pass}, view, -20);
  ASSERT_EQ(w.parts.size(), 2u);
  const RayCaster model(w);
  const Vector3d down(0, 0, -1);
  // The profiles in front: the flank's slope, the top's height.
  const auto flank = model.Cast(Vector3d(0.3, -12, 100), down);
  const auto exact = truth.Cast(Vector3d(0.3, -12, 100), down);
  ASSERT_TRUE(flank && exact);
  EXPECT_NEAR(flank->p_W.z(), exact->p_W.z(), 0.1);
  EXPECT_LT(flank->n_W.z(), 0.5);
  const auto top = model.Cast(Vector3d(0.3, 0, 100), down);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->p_W.z(), kTop, 1e-6);
  // In the shadow the backstop: its hole takes the lowest height on its border (the floor, 0),
  // lowered by the 1 mm cell.
  const auto shadow = model.Cast(Vector3d(0.3, 15, 100), down);
  ASSERT_TRUE(shadow);
  EXPECT_NEAR(shadow->p_W.z(), -1, 1e-6);
  // The backstop alone lies below every sample, on the flank and beside it too.
  const RayCaster back(Workpiece{0.6, {w.parts[1]}, {}});
  for (const auto& q : cloud) {
    if (std::abs(q.p_W.x()) > 9.99 || std::abs(q.p_W.y()) > 29.99) continue;  // the grid's edge
    const auto hit = back.Cast(Vector3d(q.p_W.x(), q.p_W.y(), 100), down);
    ASSERT_TRUE(hit);
    EXPECT_LT(hit->p_W.z(), q.p_W.z() - 0.5) << q.p_W.transpose();
  }
}

TEST(ProfileMeshTest, Stage2ModelIsLoadedFromYaml) {
  EXPECT_EQ(AdaptiveParams{}.stage2_model, Stage2Model::kProfileMesh);
  EXPECT_EQ(LoadAdaptiveParams(LoadYamlString("stage2_model: height_map")).stage2_model,
            Stage2Model::kHeightMap);
  EXPECT_THROW(LoadAdaptiveParams(LoadYamlString("stage2_model: mesh")), Error);
  // The view limit follows the sensor's incidence limit, short of edge on.
  EXPECT_EQ(ProfileViewLimitDeg(80), 85);
  EXPECT_EQ(ProfileViewLimitDeg(87), 89);
}

}  // namespace
}  // namespace povscan::planner
