// The drop-cutter against analytic answers: a plane, a sphere and a step, for ball and flat ends.

#include "machining/drop_cutter.h"

#include <gtest/gtest.h>

#include <cmath>

namespace povscan::machining {
namespace {

// A grid over [-20, 20]^2 with heights f(x, y) at the cell centres.
template <typename F>
HeightGrid Sampled(double cell, F f) {
  HeightGrid g =
      HeightGrid::Over({Eigen::Vector2d(-20, -20), Eigen::Vector2d(20, 20)}, cell, 0, "");
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const Eigen::Vector2d c = g.Centre(i, j);
      g.At(i, j) = static_cast<float>(f(c.x(), c.y()));
    }
  return g;
}

TEST(DropCutterTest, OnAPlaneBothEndsRestOnIt) {
  const HeightGrid plane = Sampled(0.25, [](double, double) { return 7.5; });
  for (ToolType type : {ToolType::kBall, ToolType::kFlat}) {
    const DropCutter cutter(plane, {type, 6, 1});
    EXPECT_NEAR(cutter.Drop(0.1, -3.3), 7.5, 1e-6);
    EXPECT_NEAR(cutter.Drop(19.9, 19.9), 7.5, 1e-6);  // near the edge: edge cells continue
  }
}

TEST(DropCutterTest, BallOnASphereTouchesAtTheNormalOffset) {
  // A sphere of radius 10 centred at z = 0: the ball's centre stays 10 + R from the sphere's.
  const double rs = 10, r = 3;
  const double cell = 0.02;
  const HeightGrid g = Sampled(cell, [&](double x, double y) {
    const double d2 = x * x + y * y;
    return d2 < rs * rs ? std::sqrt(rs * rs - d2) : 0.0;
  });
  const DropCutter cutter(g, {ToolType::kBall, 2 * r, 1});
  for (double x : {0.0, 2.0, 5.0, 8.0}) {
    const double expected = std::sqrt((rs + r) * (rs + r) - x * x) - r;
    // A column at most `cell` wide stands on the sphere: up to slope x cell too high.
    const double slope = x / std::sqrt(rs * rs - x * x);
    EXPECT_NEAR(cutter.Drop(x, 0.01), expected, slope * cell + 2e-3) << "x = " << x;
    EXPECT_GE(cutter.Drop(x, 0.01), expected - 2e-3) << "x = " << x;
  }
}

TEST(DropCutterTest, FlatOnASphereRestsOnItsHighestPointUnderTheDisc) {
  const double rs = 10, r = 3, cell = 0.02;
  const HeightGrid g = Sampled(cell, [&](double x, double y) {
    const double d2 = x * x + y * y;
    return d2 < rs * rs ? std::sqrt(rs * rs - d2) : 0.0;
  });
  const DropCutter cutter(g, {ToolType::kFlat, 2 * r, 1});
  EXPECT_NEAR(cutter.Drop(0, 0), rs, 1e-4);
  // Off the top the disc's edge nearest the top (at x - r) carries it.
  EXPECT_NEAR(cutter.Drop(6, 0), std::sqrt(rs * rs - 9.0), 0.02);
}

TEST(DropCutterTest, AtAStepTheBallRidesOverTheEdge) {
  // Low floor at z = 0 for x < 0, a step up to z = 5 for x >= 0 (on a cell boundary).
  const HeightGrid g = Sampled(0.25, [](double x, double) { return x >= 0 ? 5.0 : 0.0; });
  const double r = 3;
  const DropCutter ball(g, {ToolType::kBall, 2 * r, 1});
  const DropCutter flat(g, {ToolType::kFlat, 2 * r, 1});
  for (double d : {0.5, 1.0, 2.0, 2.9}) {  // axis d mm before the step's edge
    EXPECT_NEAR(ball.Drop(-d, 0), 5 - r + std::sqrt(r * r - d * d), 1e-5) << d;
    EXPECT_NEAR(flat.Drop(-d, 0), 5, 1e-6) << d;
  }
  EXPECT_NEAR(ball.Drop(-3.1, 0), 0, 1e-6);
  EXPECT_NEAR(flat.Drop(-3.1, 0), 0, 1e-6);
  EXPECT_NEAR(ball.Drop(1, 0), 5, 1e-6);
}

TEST(DropCutterTest, EnvelopeEqualsDropAtEveryCellCentre) {
  const HeightGrid g = Sampled(0.5, [](double x, double y) {
    return (x > 2 && x < 6 && y > -4 && y < 9) ? 12.0 : std::sin(x / 3) + 0.1 * y;
  });
  for (ToolType type : {ToolType::kBall, ToolType::kFlat}) {
    const DropCutter cutter(g, {type, 5, 1});
    const HeightGrid e = cutter.Envelope(2);
    for (int j = 0; j < g.ny; j += 7)
      for (int i = 0; i < g.nx; i += 5) {
        const Eigen::Vector2d c = g.Centre(i, j);
        ASSERT_NEAR(e.At(i, j), cutter.Drop(c.x(), c.y()), 1e-4) << i << " " << j;
      }
  }
}

}  // namespace
}  // namespace povscan::machining
