#include "parts/prism.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/pose.h"
#include "core/ray_caster.h"

namespace povscan::parts {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(PrismTest, OffsetMovesEveryEdgeByTheDistance) {
  const Polygon r = Rectangle({1, 2}, {10, 5}, 0.3);
  const Polygon in = OffsetConvex(r, 2);
  EXPECT_NEAR(Inradius(in), 3, 1e-9);  // 5 - 2
  // Each inset edge is 2 mm from its original, parallel to it.
  for (size_t i = 0; i < r.size(); ++i) {
    const Vector2d e = (r[(i + 1) % 4] - r[i]).normalized();
    const Vector2d n(-e.y(), e.x());
    EXPECT_NEAR(n.dot(in[i] - r[i]), 2, 1e-9);
    EXPECT_NEAR(n.dot(in[(i + 1) % 4] - r[i]), 2, 1e-9);
  }
  EXPECT_NEAR(Inradius(OffsetConvex(r, -1.5)), 6.5, 1e-9);
  EXPECT_THROW(OffsetConvex(r, 5.5), Error);
}

TEST(PrismTest, RingStackIsClosedAndHasThePrismsVolume) {
  const Polygon r = Rectangle({0, 0}, {4, 3}, 0.7);
  const MeshSolid m = RingStack({{r, 0}, {r, 10}});
  EXPECT_TRUE(IsClosedManifold(m));
  EXPECT_NEAR(SignedVolume(m), 8 * 6 * 10, 1e-9);
  EXPECT_THROW(RingStack({{r, 0}}), Error);
  EXPECT_THROW(RingStack({{r, 0}, {r, 0}}), Error);
  EXPECT_THROW(RingStack({{r, 0}, {RegularPolygon({0, 0}, 3, 5), 1}}), Error);
}

TEST(PrismTest, ProfileFilletsAreTangentToFloorSideAndTop) {
  SideProfile s;
  s.height_mm = 20;
  s.draft_deg = 10;
  s.top_fillet_mm = 3;
  s.foot_fillet_mm = 2;
  s.arc_steps = 8;
  const auto pts = ProfilePoints(s);
  ASSERT_EQ(pts.size(), 18u);              // 9 + 9 points, none repeated
  EXPECT_NEAR(pts.front().y(), 0, 1e-12);  // starts on the floor...
  EXPECT_NEAR(pts.back().y(), 20, 1e-12);  // ...ends on the top
  // The straight part between the rounds leans 10 degrees inwards.
  const Vector2d side = pts[9] - pts[8];
  EXPECT_NEAR(RadToDeg(std::atan2(side.x(), side.y())), 10, 1e-9);
  // Tangency: the first segment is nearly flat, the last nearly flat, heights increase.
  EXPECT_LT(std::abs((pts[1] - pts[0]).normalized().y()), 0.2);
  EXPECT_LT(std::abs((pts[17] - pts[16]).normalized().y()), 0.2);
  for (size_t i = 1; i < pts.size(); ++i) EXPECT_GT(pts[i].y(), pts[i - 1].y());
  // Without rounds: foot at 0, top edge at h tan(draft).
  const auto plain = ProfilePoints({20, 10, 0, 0, 4});
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_NEAR(plain[1].x(), 20 * std::tan(DegToRad(10)), 1e-12);
}

TEST(PrismTest, BossSeenByTheRayCasterHasItsDraftAndHeight) {
  SideProfile s;
  s.height_mm = 15;
  s.draft_deg = 8;
  const Polygon foot = Rectangle({0, 0}, {10, 6}, 0);
  const MeshSolid boss = Boss(foot, s, 10);
  EXPECT_TRUE(IsClosedManifold(boss));
  EXPECT_GT(SignedVolume(boss), 0);
  const RayCaster rc(Workpiece{0.6, {BoxSolid{{-30, -30, 0}, {30, 30, 10}}, boss}, {}});
  const auto top = rc.Cast({0, 0, 100}, {0, 0, -1});
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->p_W.z(), 25, 1e-4);
  // A horizontal ray at mid height meets the +x side at 10 - 7.5 tan(8 deg), normal tilted 8 deg.
  const auto side = rc.Cast({50, 0, 17.5}, {-1, 0, 0});
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->p_W.x(), 10 - 7.5 * std::tan(DegToRad(8)), 1e-4);
  EXPECT_NEAR(RadToDeg(std::asin(side->n_W.z())), 8, 1e-3);
  EXPECT_THROW(Boss(foot, {15, 30, 0, 0, 4}, 10), Error);  // the draft passes the inradius
}

TEST(PrismTest, PocketFrameWallsAPocketWithDraftedFaces) {
  const auto sides = PocketFrame({5, -3}, {12, 8}, 0.4, 6, 20, 5, 3, 10);
  ASSERT_EQ(sides.size(), 4u);
  Workpiece w{0.6, {BoxSolid{{-60, -60, 0}, {60, 60, 10}}}, {}};
  for (const auto& m : sides) {
    EXPECT_TRUE(IsClosedManifold(m));
    EXPECT_GT(SignedVolume(m), 0);
    w.parts.push_back(m);
  }
  const RayCaster rc(w);
  // The pocket's floor at its centre is the plate's top; the rim 20 mm above it.
  EXPECT_NEAR(rc.Cast({5, -3, 100}, {0, 0, -1})->p_W.z(), 10, 1e-4);
  const Eigen::Rotation2Dd R(0.4);
  const Vector2d rim = Vector2d(5, -3) + R * Vector2d(12 + 3, 0);  // on top of the +x wall
  EXPECT_NEAR(rc.Cast({rim.x(), rim.y(), 100}, {0, 0, -1})->p_W.z(), 30, 1e-4);
  // The inner face of the +x wall at mid depth: 12 + 10 tan(5 deg) from the centre, along u.
  const Vector2d u = R * Vector2d(1, 0);
  const Vector3d o(5, -3, 20);
  const auto hit = rc.Cast(o, Vector3d(u.x(), u.y(), 0));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 12 + 10 * std::tan(DegToRad(5)), 1e-4);
  EXPECT_THROW(PocketFrame({0, 0}, {12, 8}, 0, 2, 20, 5, 5, 10), Error);  // no wall left on top
}

}  // namespace
}  // namespace povscan::parts
