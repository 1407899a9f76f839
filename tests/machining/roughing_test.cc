// Z-level roughing: the offset contours keep the tool R + allowance from the walls, every level is
// cleared, and a pocket narrower than the tool is found and left alone.

#include "machining/roughing.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "machining/stock_sim.h"

namespace povscan::machining {
namespace {

// A 60 x 60 mm block, top at z = 20, with a pocket [x0, x1] x [y0, y1] down to z = 10.
ToolSurface Block(double cell, double x0, double x1, double y0, double y1) {
  ToolSurface s;
  s.z = HeightGrid::Over({Eigen::Vector2d(-30, -30), Eigen::Vector2d(30, 30)}, cell, 20, "");
  for (int j = 0; j < s.z.ny; ++j)
    for (int i = 0; i < s.z.nx; ++i) {
      const Eigen::Vector2d c = s.z.Centre(i, j);
      if (c.x() > x0 && c.x() < x1 && c.y() > y0 && c.y() < y1) s.z.At(i, j) = 10;
    }
  s.hole.assign(s.z.Size(), 0);
  return s;
}

TEST(RoughingTest, OutlineIsThePocketOffsetByRadiusAndAllowance) {
  const double cell = 0.25, a = 0.5;
  const ToolSurface s = Block(cell, -15, 15, -10, 10);
  RoughingParams p;
  p.tool = {ToolType::kFlat, 6, 1};
  p.step_down = 4;
  p.step_over = 2;
  const RoughingResult r = PlanRoughing(s, p, a, 21, 26, 1'000'000, 2);
  ASSERT_FALSE(r.levels.empty());
  // Levels 17, 13 and the floor at 10 + a; above 20 + a the whole block is faced too.
  EXPECT_NEAR(r.levels.back().z, 10 + a, 1e-5);
  EXPECT_TRUE(r.unreachable.empty());
  // Every feed move inside the pocket at a level below the top stays R + a from the walls
  // (within one cell: the contour runs through cell centres).
  const double off = 3 + a;
  double nearest = 1e9, farthest = 0;
  for (const Move& m : r.path.moves) {
    if (m.rapid || m.p.z() > 19) continue;
    const double dx = 15 - std::abs(m.p.x()), dy = 10 - std::abs(m.p.y());
    const double wall = std::min(dx, dy);
    nearest = std::min(nearest, wall);
    farthest = std::max(farthest, wall);
  }
  EXPECT_GE(nearest, off - 1e-6);
  EXPECT_LE(nearest, off + cell);
  // The offset outline is the rectangle shrunk by R + a.
  bool found = false;
  for (const auto& o : r.outlines) {
    Eigen::AlignedBox2d box;
    for (const auto& q : o) box.extend(q);
    if (box.max().x() < 14 && box.max().x() > 10) {
      found = true;
      EXPECT_NEAR(box.max().x(), 15 - off, cell);
      EXPECT_NEAR(box.min().x(), -15 + off, cell);
      EXPECT_NEAR(box.max().y(), 10 - off, cell);
      EXPECT_NEAR(box.min().y(), -10 + off, cell);
    }
  }
  EXPECT_TRUE(found);
}

TEST(RoughingTest, ClearsEveryLevelDownToTheAllowance) {
  const double cell = 0.25, a = 0.5;
  const ToolSurface s = Block(cell, -15, 15, -10, 10);
  RoughingParams p;
  p.tool = {ToolType::kFlat, 6, 1};
  p.step_down = 4;
  p.step_over = 2.5;
  const RoughingResult r = PlanRoughing(s, p, a, 21, 26, 1'000'000, 2);
  HeightGrid stock = HeightGrid::Over(s.z.Extent(), 0.1, 21, "");
  const SweepStats st = SweepTool(r.path.moves, p.tool, {0, 0, 26}, &stock, 2);
  EXPECT_EQ(st.rapid_cuts, 0);
  // Inside the pocket, R + a and more from its walls, the floor is at 10 + a exactly; nowhere is
  // the part (with its allowance) cut.
  for (int j = 0; j < stock.ny; ++j)
    for (int i = 0; i < stock.nx; ++i) {
      const Eigen::Vector2d c = stock.Centre(i, j);
      const bool in_pocket = std::abs(c.x()) < 15 && std::abs(c.y()) < 10;
      const double part = in_pocket ? 10 : 20;
      ASSERT_GE(stock.At(i, j), part + a - 1e-4) << c.transpose();
      if (std::abs(c.x()) < 15 - 3.6 && std::abs(c.y()) < 10 - 3.6) {
        ASSERT_NEAR(stock.At(i, j), 10 + a, 1e-4) << c.transpose();
      }
      if (!in_pocket && (std::abs(c.x()) > 15.2 || std::abs(c.y()) > 10.2)) {
        ASSERT_NEAR(stock.At(i, j), 20 + a, 1e-4) << c.transpose();
      }
    }
}

TEST(RoughingTest, ATooNarrowPocketIsReportedAndLeftAlone) {
  const double cell = 0.25;
  const ToolSurface s = Block(cell, -2, 2, -12, 12);  // a slot 4 mm wide
  RoughingParams p;
  p.tool = {ToolType::kFlat, 6, 1};
  p.step_down = 5;
  p.step_over = 2;
  const RoughingResult r = PlanRoughing(s, p, 0.2, 20.5, 25, 1'000'000, 2);
  ASSERT_EQ(r.unreachable.size(), 1u);
  const Pocket& k = r.unreachable[0];
  EXPECT_NEAR(k.width_mm, 4, 2 * cell);
  EXPECT_NEAR(k.floor_z, 10, 1e-6);
  EXPECT_NEAR(k.box.min().x(), -2, cell);
  EXPECT_NEAR(k.box.max().y(), 12, cell);
  EXPECT_NE(k.Describe(p.tool).find("does not fit the pocket"), std::string::npos);
  for (const Move& m : r.path.moves)
    if (!m.rapid) {
      ASSERT_GE(m.p.z(), 20 + 0.2 - 1e-6);  // only the top is faced
    }
  // A 3 mm tool fits.
  p.tool.diameter = 3;
  p.step_over = 1.5;
  EXPECT_TRUE(PlanRoughing(s, p, 0.2, 20.5, 25, 1'000'000, 2).unreachable.empty());
}

TEST(RoughingTest, RingsAreNoFurtherApartThanTheStepOver) {
  HeightGrid g = HeightGrid::Over({Eigen::Vector2d(0, 0), Eigen::Vector2d(20, 10)}, 0.1, 0, "");
  std::vector<uint8_t> all(g.Size(), 1);
  const auto rings = ClearingRings(all, g, 1.5);
  // Rings inset 0.05 (cell centres), then 1.5 mm apart, until the 10 mm side is used up.
  ASSERT_EQ(rings.size(), 4u);
  for (size_t k = 0; k < rings.size(); ++k) {
    Eigen::AlignedBox2d box;
    for (const auto& q : rings[k].points) box.extend(q);
    EXPECT_EQ(rings[k].k, static_cast<int>(k));
    EXPECT_NEAR(box.min().y(), 0.05 + 1.5 * k, 0.1) << k;
  }
}

TEST(RoughingTest, TooManyMovesAreRefusedBeforeTheyAreMade) {
  const ToolSurface s = Block(0.25, -15, 15, -10, 10);
  RoughingParams p;
  p.tool = {ToolType::kFlat, 6, 1};
  p.step_over = 1;
  EXPECT_THROW(PlanRoughing(s, p, 0.5, 21, 26, 100, 2), Error);
}

}  // namespace
}  // namespace povscan::machining
