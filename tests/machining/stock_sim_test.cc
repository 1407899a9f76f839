// The stock-removal sweep against closed forms: a ball's groove, the scallop between two passes,
// a sloped move, and a rapid through the stock.

#include "machining/stock_sim.h"

#include <gtest/gtest.h>

#include <cmath>

#include "machining/finishing.h"

namespace povscan::machining {
namespace {

HeightGrid Stock(double cell, float top) {
  return HeightGrid::Over({Eigen::Vector2d(-10, -10), Eigen::Vector2d(10, 10)}, cell, top, "");
}

TEST(StockSimTest, BallGrooveHasTheBallsProfile) {
  HeightGrid g = Stock(0.05, 10);
  const Tool ball{ToolType::kBall, 6, 1};
  const std::vector<Move> moves = {{false, {-8, 0, 8}, 100}, {false, {8, 0, 8}, 100}};
  SweepTool(moves, ball, {-8, 0, 8}, &g, 2);
  for (int j = 0; j < g.ny; ++j) {
    const Eigen::Vector2d c = g.Centre(g.ColumnOf(0.01), j);
    const double y = c.y();
    const double expected = std::abs(y) < 3 ? std::min(10.0, 8 + 3 - std::sqrt(9 - y * y)) : 10;
    ASSERT_NEAR(g.At(g.ColumnOf(0.01), j), expected, 1e-5) << y;
  }
  // Beyond the end the ball's round end: at x = 9, y = 0 the sphere is 1 mm off its axis.
  EXPECT_NEAR(g.At(g.ColumnOf(9.0 + 0.025), g.RowOf(0.025)),
              8 + 3 - std::sqrt(9 - 1.025 * 1.025 - 0.025 * 0.025),
              1e-5);
}

TEST(StockSimTest, TwoPassesLeaveTheAnalyticScallop) {
  const double s = 0.5, r = 3;
  HeightGrid g = Stock(0.05, 10);
  const Tool ball{ToolType::kBall, 2 * r, 1};
  // Lines at y = -0.275 and 0.225: cell centres lie on both and on the midpoint y = -0.025.
  const std::vector<Move> moves = {{false, {-5, -0.275, 5}, 100},
                                   {false, {5, -0.275, 5}, 100},
                                   {false, {5, 0.225, 5}, 100},
                                   {false, {-5, 0.225, 5}, 100}};
  SweepTool(moves, ball, {-5, -0.275, 5}, &g, 2);
  const int i = g.ColumnOf(0.01);
  EXPECT_NEAR(g.At(i, g.RowOf(-0.025)) - 5, ScallopHeight(r, s), 2e-6);
  EXPECT_NEAR(ScallopHeight(r, s), 3 - std::sqrt(9 - 0.0625), 1e-12);
  EXPECT_NEAR(g.At(i, g.RowOf(0.225)), 5, 2e-6);
}

TEST(StockSimTest, SlopedMoveMatchesSampledSweep) {
  const Tool tools[] = {{ToolType::kBall, 4, 1}, {ToolType::kFlat, 4, 1}};
  const Eigen::Vector3d a(-3, -1, 2), b(4, 2, 6);
  for (const Tool& t : tools)
    for (double qx : {-4.0, -1.0, 0.5, 3.0, 5.5})
      for (double qy : {-2.0, 0.0, 1.0, 3.5}) {
        const Eigen::Vector2d q(qx, qy);
        double best = std::numeric_limits<double>::infinity();
        for (int n = 0; n <= 200000; ++n) {  // brute force along the move
          const Eigen::Vector3d p = a + (b - a) * (n / 200000.0);
          const double d2 = (q - p.head<2>()).squaredNorm();
          if (d2 > t.Radius() * t.Radius()) continue;
          const double z = t.type == ToolType::kBall
                               ? p.z() + t.Radius() - std::sqrt(t.Radius() * t.Radius() - d2)
                               : p.z();
          best = std::min(best, z);
        }
        const double got = LowestOver(t, a, b, q);
        if (std::isinf(best)) {
          EXPECT_TRUE(std::isinf(got)) << qx << " " << qy;
        } else {
          EXPECT_NEAR(got, best, 2e-4) << ToolTypeName(t.type) << " " << qx << " " << qy;
        }
      }
}

TEST(StockSimTest, ARapidThroughTheStockIsCounted) {
  HeightGrid g = Stock(0.1, 10);
  const std::vector<Move> moves = {{true, {5, 0, 9}, 0}};
  const SweepStats st = SweepTool(moves, {ToolType::kFlat, 2, 1}, {-5, 0, 9}, &g, 2);
  EXPECT_GT(st.rapid_cuts, 0);
  EXPECT_NEAR(st.rapid_cut_depth_mm, 1, 1e-5);
  EXPECT_NEAR(st.removed_mm3, 1.0 * (10 * 2 + M_PI), 0.5);  // a 2 mm wide slot 1 mm deep
}

}  // namespace
}  // namespace povscan::machining
