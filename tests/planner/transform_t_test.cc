// Transform T (Borangiu et al. 2008, eqs 1-4): its stated properties and the paper's two uses.

#include "planner/transform_t.h"

#include <gmock/gmock.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace povscan::planner {
namespace {

TEST(TransformTTest, CircleAboutTheCentreBecomesAHorizontalLine) {
  const Point2 O(12, 40);
  for (double R : {1.0, 25.0, 140.0})
    for (double a = -1.5; a <= 1.5; a += 0.05) {
      const Point2 P = O + R * Point2(std::sin(a), -std::cos(a));
      const Point2 Pp = TransformT(O, P);
      EXPECT_NEAR(Pp.y(), O.y() - R, 1e-12);
      EXPECT_NEAR(Pp.x(), O.x() + a, 1e-12);  // and the angle is alpha
    }
}

TEST(TransformTTest, RayFromTheCentreBecomesAVerticalLine) {
  const Point2 O(-5, 100);
  for (double a : {-1.2, -0.3, 0.0, 0.4, 1.0}) {
    const Point2 dir(std::sin(a), -std::cos(a));
    double last_y = 1e9;
    for (double s = 0.5; s < 300; s *= 1.7) {
      const Point2 Pp = TransformT(O, O + s * dir);
      EXPECT_NEAR(Pp.x(), O.x() + a, 1e-12);
      EXPECT_LT(Pp.y(), last_y);  // further along the ray: lower
      last_y = Pp.y();
    }
  }
}

TEST(TransformTTest, MatchesTheEquationsAndInverts) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-100, 100);
  const Point2 O(3, 150);
  for (int i = 0; i < 1000; ++i) {
    const Point2 P(u(rng), u(rng));  // below O: y0 - py > 0, where atan's form applies
    const Point2 Pp = TransformT(O, P);
    EXPECT_NEAR(Pp.x(), O.x() + std::atan((P.x() - O.x()) / (O.y() - P.y())), 1e-12);
    EXPECT_NEAR(Pp.y(), O.y() - (P - O).norm(), 1e-12);
    EXPECT_NEAR((InverseTransformT(O, Pp) - P).norm(), 0, 1e-9);
  }
  EXPECT_THROW(TransformT(O, O), Error);
}

// The paper's Fig. 3: a floor 200 mm below O and a vertical wall at x = -20 whose top is 160 mm
// below O. From O the wall's top edge shadows the floor for x in [-25, -20]; in T's image the wall
// folds back over the floor (a concavity), which is how VisibleFrom finds it.
std::vector<Point2> Fig3Profile() {
  std::vector<Point2> p;
  for (double x = -60; x < -20; x += 0.5) p.push_back({x, -200});
  p.push_back({-20, -200});
  for (double y = -199; y <= -160; y += 1) p.push_back({-20, y});
  for (double x = -19.5; x <= 60; x += 0.5) p.push_back({x, -160});
  return p;
}

TEST(TransformTTest, WallShadowIsTheFoldOfTheImage) {
  const auto profile = Fig3Profile();
  const auto vis = VisibleFrom({0, 0}, profile);
  for (size_t i = 0; i < profile.size(); ++i) {
    const Point2& p = profile[i];
    bool expect;
    if (p.y() == -200 && p.x() < -20)
      expect = p.x() < -25 - 1e-9;  // the shadow of the wall's top edge
    else if (p.x() == -20)
      expect = false;  // the wall faces away from O (it is seen edge-on at its top)
    else
      expect = true;
    if (p.x() == -20 && p.y() == -160) expect = true;  // the top edge itself
    EXPECT_EQ(vis[i], expect) << "at " << p.transpose();
  }
  // From a centre beyond the wall (x < -20) the floor next to it is in view.
  const auto vis2 = VisibleFrom({-40, 0}, profile);
  for (size_t i = 0; i < profile.size(); ++i)
    if (profile[i].y() == -200 && profile[i].x() < -20) {
      EXPECT_TRUE(vis2[i]) << profile[i].transpose();
    }
}

TEST(TransformTTest, SideCrossingsReadOffTheImage) {
  // A ray from an apex at (0, 30) at 0.2 rad meets the Fig. 3 profile on the upper level.
  const Point2 apex(0, 30);
  const auto hits = SideCrossings(apex, 0.2, Fig3Profile());
  ASSERT_EQ(hits.size(), 1u);
  EXPECT_NEAR(hits[0].y(), -160, 1e-9);
  EXPECT_NEAR(hits[0].x(), 190 * std::tan(0.2), 1e-6);
  // Towards the wall at -0.2 rad the ray passes over the wall's top (it reaches x = -20 at
  // y = 30 - 20 / tan 0.2 = -68.7) and meets the floor at x = -230 tan 0.2.
  const auto left = SideCrossings(apex, -0.2, Fig3Profile());
  ASSERT_EQ(left.size(), 1u);
  EXPECT_NEAR(left[0].y(), -200, 1e-9);
  EXPECT_NEAR(left[0].x(), -230 * std::tan(0.2), 1e-6);
  // From an apex over the floor beside the wall, a ray towards it meets the wall's face.
  const auto wall = SideCrossings(Point2(-40, -150), 0.6, Fig3Profile());
  ASSERT_EQ(wall.size(), 1u);
  EXPECT_NEAR(wall[0].x(), -20, 1e-6);
  EXPECT_NEAR(wall[0].y(), -150 - 20 / std::tan(0.6), 1e-6);
}

}  // namespace
}  // namespace povscan::planner
