// The field-of-view trapezoid and what the probe measures of hand-made profiles.

#include "planner/fov_model.h"

#include <gmock/gmock.h>

#include <cmath>

#include "tests/test_utilities/paper_probe.h"

namespace povscan::planner {
namespace {

TEST(FovTrapezoidTest, PaperProbeFigures) {
  const FovTrapezoid t = MakeFovTrapezoid(test::PaperProbe());
  EXPECT_NEAR(t.near_mm, 71, 1e-6);
  EXPECT_NEAR(t.far_mm, 242, 1e-6);
  EXPECT_NEAR(t.half_near_mm, 15.5, 1e-6);
  EXPECT_NEAR(t.half_far_mm, 41.5, 1e-6);
  // O' lies 30.94 mm behind O: the sides meet above the laser origin, not at it.
  EXPECT_NEAR(t.apex.y(), 30.94, 0.01);
  EXPECT_NEAR(t.apex.x(), 0, 1e-9);
  // The sides pass through the corners: both corners on each side are at the side's angle.
  const double a = t.SideAngle();
  EXPECT_NEAR(std::atan2(t.half_near_mm, t.near_mm + t.apex.y()), a, 1e-6);
  EXPECT_TRUE(t.Contains({0, -150}));
  EXPECT_TRUE(t.Contains({15.5, -71}));
  EXPECT_FALSE(t.Contains({16, -71}));
  EXPECT_FALSE(t.Contains({0, -70}));
  EXPECT_FALSE(t.Contains({0, -243}));
  EXPECT_TRUE(t.Contains({-41.5, -242}));
}

// The Fig. 3 profile seen from a pass centred right of the wall: the floor in the wall's laser
// shadow is not measured even where it is inside the trapezoid; the top is measured out to the
// trapezoid's sides.
TEST(FovVisibilityTest, Fig3WallShadowsTheFloor) {
  const FovTrapezoid t = MakeFovTrapezoid(test::PaperProbe());
  std::vector<Point2> profile;
  for (double x = -60; x < -20; x += 0.25) profile.push_back({x, -200});
  for (double y = -200; y < -160; y += 1) profile.push_back({-20, y});
  for (double x = -20; x <= 60; x += 0.25) profile.push_back({x, -160});
  const PlaneVisibility v = Visibility(t, profile);
  const double half_200 = 15.5 + (200 - 71) / (242.0 - 71) * 26;  // 35.1 mm
  for (size_t i = 0; i < profile.size(); ++i) {
    const Point2& p = profile[i];
    if (p.y() == -200 && p.x() < -20) {
      EXPECT_EQ(v.in_trapezoid[i], p.x() >= -half_200 - 1e-9) << p.transpose();
      EXPECT_EQ(v.laser_reaches[i], p.x() < -25) << p.transpose();
      EXPECT_FALSE(v.measured[i] && p.x() >= -25) << p.transpose();
    }
    if (p.y() == -160 && p.x() > -20) {
      const double half_160 = 15.5 + (160 - 71) / (242.0 - 71) * 26;
      EXPECT_EQ(v.measured[i], std::abs(p.x()) <= half_160 + 1e-9) << p.transpose();
    }
  }
  // Measured floor: exactly the vertices with x in [-35.11, -25), the part of the trapezoid the
  // wall does not shadow (-35.00 to -25.25 in 0.25 mm steps: 40 vertices).
  int floor_measured = 0;
  for (size_t i = 0; i < profile.size(); ++i)
    floor_measured += v.measured[i] && profile[i].y() == -200 && profile[i].x() < -20;
  EXPECT_EQ(floor_measured, 40);
}

TEST(NextPassRuleTest, UpperLeftCornerTakesTheLastDetectedPoint) {
  const FovTrapezoid t = MakeFovTrapezoid(test::PaperProbe());
  // The previous pass detected points out to x = 37.2: the next pass centres at 37.2 + 15.5, so
  // its near range starts where the last one's data ended and at every deeper level it overlaps.
  const double c = NextPassCentre(37.2, t);
  EXPECT_NEAR(c, 37.2 + 15.5, 1e-9);
  EXPECT_NEAR(c + t.UpperLeft().x(), 37.2, 1e-12);
  for (double depth = 71; depth <= 242; depth += 10) {
    const double half = 15.5 + (depth - 71) / (242.0 - 71) * 26;
    EXPECT_LE(c - half, 37.2 + 1e-9);
  }
}

TEST(NextPassRuleTest, TrapezoidCutAtThePartTopWidensTheStep) {
  const FovTrapezoid t = MakeFovTrapezoid(test::PaperProbe());
  // A part whose top is 197 mm from the laser: nothing is nearer, so the corner that matters is
  // the trapezoid's left end at 197 mm (half width 15.5 + 126 / 171 * 26 mm).
  const FovTrapezoid cut = t.CutAbove(197);
  const double half = 15.5 + (197 - 71) / (242.0 - 71) * 26;
  EXPECT_NEAR(cut.near_mm, 197, 1e-12);
  EXPECT_NEAR(cut.half_near_mm, half, 1e-9);
  EXPECT_NEAR(NextPassCentre(37.2, cut), 37.2 + half, 1e-9);
  // The same sides: below the cut both contain the same points; above it the cut contains none.
  for (double depth = 150; depth <= 242; depth += 1)
    for (double x = -45; x <= 45; x += 0.5)
      EXPECT_EQ(cut.Contains({x, -depth}), depth >= 197 && t.Contains({x, -depth}))
          << x << " " << depth;
  // Cutting above the near range changes nothing.
  EXPECT_EQ(t.CutAbove(50).near_mm, t.near_mm);
  EXPECT_EQ(t.CutAbove(50).half_near_mm, t.half_near_mm);
}

}  // namespace
}  // namespace povscan::planner
