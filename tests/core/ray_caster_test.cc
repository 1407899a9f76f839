#include "core/ray_caster.h"

#include <cmath>
#include <random>

#include "tests/test_utilities/eigen_matchers.h"

namespace povscan {
namespace {

using Eigen::Vector3d;
using test::CompareMatrices;

TEST(RayCasterTest, BoxTopAndSide) {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-10, -10, 0}, {10, 10, 5}});
  const RayCaster rc(w);
  const auto top = rc.Cast({1, 2, 100}, {0, 0, -1});
  ASSERT_TRUE(top);
  EXPECT_DOUBLE_EQ(top->t, 95);
  EXPECT_TRUE(CompareMatrices(top->n_W, Vector3d(0, 0, 1), 0));
  const auto side = rc.Cast({-50, 0, 2}, {1, 0, 0});
  ASSERT_TRUE(side);
  EXPECT_DOUBLE_EQ(side->p_W.x(), -10);
  EXPECT_TRUE(CompareMatrices(side->n_W, Vector3d(-1, 0, 0), 0));
  EXPECT_FALSE(rc.Cast({0, 0, 100}, {0, 0, 1}));
}

TEST(RayCasterTest, SphereObliqueHitIsOnTheSurface) {
  Workpiece w;
  w.parts.push_back(SphereSolid{{3, -2, 10}, 7.5});
  const RayCaster rc(w);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-6, 6);
  int hits = 0;
  for (int i = 0; i < 500; ++i) {
    const Vector3d o(0, 0, 200);
    const Vector3d target(3 + u(rng), -2 + u(rng), 10);
    const Vector3d d = (target - o).normalized();
    const auto h = rc.Cast(o, d);
    if (!h) continue;
    ++hits;
    EXPECT_NEAR((h->p_W - Vector3d(3, -2, 10)).norm(), 7.5, 1e-10);
    EXPECT_LT(h->n_W.dot(d), 0);
  }
  EXPECT_GT(hits, 300);
}

TEST(RayCasterTest, CylinderSideAndCap) {
  Workpiece w;
  w.parts.push_back(CylinderSolid{{0, 0, 0}, {0, 0, 20}, 5});
  const RayCaster rc(w);
  const auto cap = rc.Cast({1, 1, 50}, {0, 0, -1});
  ASSERT_TRUE(cap);
  EXPECT_DOUBLE_EQ(cap->p_W.z(), 20);
  const auto side = rc.Cast({-30, 0, 10}, {1, 0, 0});
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->p_W.x(), -5, 1e-12);
  EXPECT_FALSE(rc.Cast({6, 0, 50}, {0, 0, -1}));
}

TEST(RayCasterTest, UnionTakesTheNearestSurface) {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-10, -10, 0}, {10, 10, 5}});
  w.parts.push_back(SphereSolid{{0, 0, 5}, 3});
  const RayCaster rc(w);
  const auto h = rc.Cast({0, 0, 100}, {0, 0, -1});
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->p_W.z(), 8, 1e-12);
  EXPECT_EQ(h->part, 1);
  EXPECT_FALSE(rc.SegmentClear({0, 0, 100}, {0, 0, 6}));
  EXPECT_TRUE(rc.SegmentClear({0, 0, 100}, {0, 0, 8}, 1e-6));
}

TEST(RayCasterTest, MeshHitIsRefinedInDouble) {
  // A tilted square plate of two triangles; every hit must lie on its plane to 1e-9 mm.
  MeshSolid m;
  const Vector3d n = Vector3d(0.2, -0.3, 1).normalized();
  const Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  const Vector3d c(1.234, 5.678, 30);
  for (const auto& [s, t] :
       std::vector<std::pair<double, double>>{{-40, -40}, {40, -40}, {40, 40}, {-40, 40}})
    m.vertices.push_back(c + s * a + t * b);
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  Workpiece w;
  w.parts.push_back(m);
  const RayCaster rc(w);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int i = 0; i < 200; ++i) {
    const Vector3d o(u(rng), u(rng), 250);
    const Vector3d d = (Vector3d(u(rng), u(rng), 0) - o).normalized();
    const auto h = rc.Cast(o, d);
    ASSERT_TRUE(h);
    EXPECT_NEAR((h->p_W - c).dot(n), 0, 1e-9);
    EXPECT_NEAR(std::abs(h->n_W.dot(n)), 1, 1e-12);
  }
}

TEST(RayCasterTest, NoRaySlipsThroughTheEdgesOfAFineMesh) {
  // A height field of 0.1 mm triangles 150 mm from the origin, where a float's error is 1e-4 of a
  // triangle: every ray that ends on it must meet it, on the surface. A third of the rays come
  // from above, a third fall vertically on a vertex column's line, and a third graze the surface
  // at 1-5 deg. (Refusing Embree's triangle when the double barycentrics fell outside it by more
  // than 1e-5 let 23 of these rays through.)
  constexpr int kCells = 200;
  constexpr double kCell = 0.1, kOffset = 150, kEnd = kOffset + kCells * kCell;
  auto height = [](double x, double y) { return 10 + 3 * std::sin(0.37 * x) * std::cos(0.23 * y); };
  MeshSolid m;
  for (int j = 0; j <= kCells; ++j)
    for (int i = 0; i <= kCells; ++i) {
      const double x = kOffset + i * kCell, y = kOffset + j * kCell;
      m.vertices.push_back(Vector3d(x, y, height(x, y)));
    }
  for (int j = 0; j < kCells; ++j)
    for (int i = 0; i < kCells; ++i) {
      const int a = j * (kCells + 1) + i, b = a + 1, c = a + kCells + 1, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  Workpiece w;
  w.parts.push_back(m);
  const RayCaster rc(w);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.05 * kCells * kCell, 0.95 * kCells * kCell);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI), elevation(1, 5);
  int missed = 0, off_surface = 0, grazing = 0;
  for (int k = 0; k < 300000; ++k) {
    const double tx = kOffset + u(rng), ty = kOffset + u(rng);
    Vector3d o(kOffset + u(rng), kOffset + u(rng), 300), d;
    if (k % 3 == 0) {  // from above, towards a point below the surface
      d = (Vector3d(tx, ty, 0) - o).normalized();
    } else if (k % 3 == 1) {  // vertically onto a vertex column's line
      o.x() = kOffset + std::round((o.x() - kOffset) / kCell) * kCell;
      d = Vector3d(0, 0, -1);
    } else {  // at 1-5 deg from 10 mm away above the surface to 0.01 mm below it (and the mesh)
      const double az = angle(rng), el = elevation(rng) * M_PI / 180;
      d = Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), -std::sin(el));
      o = Vector3d(tx, ty, height(tx, ty) - 0.01) - 10 * d;
      const bool inside = std::min(o.x(), o.y()) > kOffset && std::max(o.x(), o.y()) < kEnd;
      if (!inside || o.z() < height(o.x(), o.y()) + 0.01) continue;  // it need not cross
      ++grazing;
    }
    const auto h = rc.Cast(o, d);
    if (!h) {
      ++missed;
      continue;
    }
    // Within a triangle the mesh is linear; the sine bends away from it by under 0.005 mm.
    off_surface += std::abs(h->p_W.z() - height(h->p_W.x(), h->p_W.y())) > 0.01;
  }
  EXPECT_EQ(missed, 0);
  EXPECT_EQ(off_surface, 0);
  EXPECT_GT(grazing, 20000);
}

}  // namespace
}  // namespace povscan

namespace povscan {
namespace {

TEST(RayCasterInsideTest, PrimitivesAndClosedMesh) {
  Workpiece w;
  w.parts.push_back(BoxSolid{{0, 0, 0}, {10, 10, 10}});
  w.parts.push_back(SphereSolid{{30, 0, 0}, 5});
  w.parts.push_back(CylinderSolid{{60, 0, 0}, {60, 0, 20}, 4});
  // A closed cube of side 10 at x in [90, 100].
  const MeshSolid cube = MakeBoxMesh({90, 0, 0}, 10 * Eigen::Matrix3d::Identity());
  w.parts.push_back(cube);
  const RayCaster rc(w);
  EXPECT_TRUE(rc.Inside({5, 5, 5}));
  EXPECT_FALSE(rc.Inside({5, 5, 10.001}));
  EXPECT_TRUE(rc.Inside({32, 0, 0}));
  EXPECT_FALSE(rc.Inside({36, 0, 0}));
  EXPECT_TRUE(rc.Inside({61, 1, 19}));
  EXPECT_FALSE(rc.Inside({61, 1, 21}));
  EXPECT_TRUE(rc.Inside({95.3, 4.1, 6.7}));
  EXPECT_FALSE(rc.Inside({103, 4.1, 6.7}));
  EXPECT_FALSE(rc.Inside({95.3, 4.1, 12}));
}

}  // namespace
}  // namespace povscan
