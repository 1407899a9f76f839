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
  // Tangency: both ends of the straight side lie on the drafted line through the foot offset by
  // the foot round's flare, every arc point is its radius from its centre, the arcs' end chords
  // turn by the arc step only, heights increase.
  const double t = std::tan(DegToRad(10));
  const Vector2d foot_centre(-2 * (1 - std::sin(DegToRad(10))) / std::cos(DegToRad(10)), 2);
  const Vector2d top_centre(17 * t + 3 / std::cos(DegToRad(10)), 17);
  for (int i = 0; i <= 8; ++i) {
    EXPECT_NEAR((pts[i] - foot_centre).norm(), 2, 1e-9);
    EXPECT_NEAR((pts[9 + i] - top_centre).norm(), 3, 1e-9);
  }
  EXPECT_NEAR(pts[8].x() - pts[8].y() * t, pts[9].x() - pts[9].y() * t, 1e-9);  // one line
  EXPECT_NEAR(pts[8].x() - pts[8].y() * t, 0, 1e-9);  // ...through the foot (0, 0)
  EXPECT_NEAR(pts[0].x(), foot_centre.x(), 1e-12);    // the floor's tangent point
  EXPECT_NEAR(pts[17].x(), top_centre.x(), 1e-12);    // the top's tangent point
  for (size_t i = 1; i < pts.size(); ++i) EXPECT_GT(pts[i].y(), pts[i - 1].y());
  EXPECT_THROW(ProfilePoints({20, 10, 3, 2, 0}), Error);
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

TEST(PrismTest, DomeIsACapOfTheSphere) {
  const MeshSolid d = Dome({3, 4}, 20, 8, 10);
  EXPECT_TRUE(IsClosedManifold(d));
  EXPECT_GT(SignedVolume(d), 0);
  double top = -1e9, foot = 0;
  for (const auto& v : d.vertices) {
    top = std::max(top, v.z());
    if (std::abs(v.z() - 10) < 1e-9) foot = std::max(foot, (v.head<2>() - Vector2d(3, 4)).norm());
    if (v.z() > 10) {  // on the sphere about (3, 4, 10 + 8 - 20)
      EXPECT_NEAR((v - Vector3d(3, 4, -2)).norm(), 20, 1e-9);
    }
  }
  EXPECT_NEAR(top, 18 - 0.01, 1e-9);  // the flat top 0.01 mm below the apex
  EXPECT_NEAR(foot, std::sqrt(20.0 * 20 - 12 * 12), 1e-9);
  EXPECT_THROW(Dome({0, 0}, 5, 6, 0), Error);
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
  const auto floor = rc.Cast({5, -3, 100}, {0, 0, -1});
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->p_W.z(), 10, 1e-4);
  const Eigen::Rotation2Dd R(0.4);
  const Vector2d rim = Vector2d(5, -3) + R * Vector2d(12 + 3, 0);  // on top of the +x wall
  const auto top = rc.Cast({rim.x(), rim.y(), 100}, {0, 0, -1});
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->p_W.z(), 30, 1e-4);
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
