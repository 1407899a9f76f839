// Toolpath building: rounding as the program prints it (z never down), and thinning that never
// cuts below a dropped point and keeps every corner.

#include "machining/toolpath.h"

#include <gtest/gtest.h>

#include <cmath>

namespace povscan::machining {
namespace {

TEST(ToolpathTest, RoundsToTheProgramsResolutionZUpwards) {
  EXPECT_DOUBLE_EQ(RoundNgc(1.23456), 1.2346);
  EXPECT_DOUBLE_EQ(RoundNgc(1.23451, true), 1.2346);
  EXPECT_DOUBLE_EQ(RoundNgc(1.2345, true), 1.2345);  // already on the grid: unchanged
  Toolpath t;
  t.Feed({0.00004, -0.00004, 2.00001}, 100);
  EXPECT_EQ(t.moves[0].p.x(), 0.0);
  EXPECT_GE(t.moves[0].p.z(), 2.00001);
}

TEST(ToolpathTest, ThinningStaysWithinTheBandAboveEveryPoint) {
  std::vector<double> t, z;
  for (int k = 0; k <= 200; ++k) {
    t.push_back(0.25 * k);
    z.push_back(k < 100 ? 5.0 : 5 + 0.1 * std::sin(0.3 * k));  // flat, then a wave
  }
  const std::vector<size_t> keep = ThinAbove(t, z, 1e-4);
  ASSERT_GE(keep.size(), 3u);
  EXPECT_EQ(keep.front(), 0u);
  EXPECT_EQ(keep.back(), 200u);
  EXPECT_EQ(keep[1], 99u);  // the flat run (points 0..99) is one move
  for (size_t s = 1; s < keep.size(); ++s)
    for (size_t m = keep[s - 1]; m <= keep[s]; ++m) {
      const double f = (t[m] - t[keep[s - 1]]) / (t[keep[s]] - t[keep[s - 1]]);
      const double line = z[keep[s - 1]] + f * (z[keep[s]] - z[keep[s - 1]]);
      ASSERT_GE(line, z[m] - 1e-12) << m;
      ASSERT_LE(line, z[m] + 1e-4 + 1e-12) << m;
    }
}

TEST(ToolpathTest, FeedAlongKeepsCornersOfALoop) {
  // A square loop at one height: thinning in (distance, z) alone would cut its corners.
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k < 10; ++k) p.emplace_back(k, 0);
  for (int k = 0; k < 10; ++k) p.emplace_back(10, k);
  for (int k = 0; k < 10; ++k) p.emplace_back(10 - k, 10);
  for (int k = 0; k <= 10; ++k) p.emplace_back(0, 10 - k);
  Toolpath t;
  t.FeedAlong(p, std::vector<double>(p.size(), 3.0), 500);
  ASSERT_EQ(t.moves.size(), 5u);
  EXPECT_EQ(t.moves[1].p, Eigen::Vector3d(10, 0, 3));
  EXPECT_EQ(t.moves[2].p, Eigen::Vector3d(10, 10, 3));
  EXPECT_EQ(t.moves[3].p, Eigen::Vector3d(0, 10, 3));
  EXPECT_EQ(t.moves[4].p, Eigen::Vector3d(0, 0, 3));
}

TEST(ToolpathTest, EnterRetractsApproachesAndPlunges) {
  Toolpath t;
  t.safe_z = 20;
  t.Rapid({0, 0, 20});
  t.Feed({0, 0, 5}, 100);
  t.Enter({3, 4, 6}, 8, 50);
  ASSERT_EQ(t.moves.size(), 6u);
  EXPECT_TRUE(t.moves[2].rapid);  // up to the safe height
  EXPECT_EQ(t.moves[2].p, Eigen::Vector3d(0, 0, 20));
  EXPECT_EQ(t.moves[3].p, Eigen::Vector3d(3, 4, 20));
  EXPECT_EQ(t.moves[4].p, Eigen::Vector3d(3, 4, 8));
  EXPECT_FALSE(t.moves[5].rapid);
  EXPECT_DOUBLE_EQ(t.moves[5].feed, 50);
  EXPECT_DOUBLE_EQ(t.FeedLength(), 15 + 2);
}

}  // namespace
}  // namespace povscan::machining
