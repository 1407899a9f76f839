#include "sync/pose_interpolation.h"

#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::sync {
namespace {

std::vector<LatchedSample> Track() {
  std::vector<LatchedSample> s;
  for (int i = 0; i < 10; ++i)
    s.push_back({uint64_t(i), 0.01 * i, ToTransform({10.0 * i, 0, 0, 9.0 * i, 90, 0})});
  return s;
}

TEST(PoseInterpolationTest, LinearPositionAndSlerp) {
  const PoseTrack t(Track());
  const FramePose f = t.At(0.025, {});
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.X.translation().x(), 25, 1e-9);
  const VPlusLocation l = ToVPlus(f.X);
  EXPECT_NEAR(l.yaw, 22.5, 1e-9);  // rotation about a fixed axis: SLERP is linear in angle
  EXPECT_NEAR(l.pitch, 90, 1e-9);
}

TEST(PoseInterpolationTest, WithoutInterpolationTheNextLatchIsUsed) {
  // The latch a frame's pulse triggered comes at or after the frame.
  const PoseTrack t(Track());
  InterpolationParams p;
  p.interpolate = false;
  const FramePose f = t.At(0.0215, p);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.X.translation().x(), 30, 1e-9);
  EXPECT_NEAR(t.At(0.02, p).X.translation().x(), 20, 1e-9);
  // A stamp up to one timer tick before the frame is still the frame's own latch.
  EXPECT_NEAR(t.At(0.0205, p).X.translation().x(), 20, 1e-9);
  EXPECT_EQ(t.At(0.095, p).flag, "after_span");
}

TEST(PoseInterpolationTest, LatencyShiftsTheTimestamps) {
  const PoseTrack t(Track());
  InterpolationParams p;
  p.latency_s = 0.005;  // each location was read 5 ms after its timestamp
  EXPECT_NEAR(t.At(0.025, p).X.translation().x(), 20, 1e-9);
}

TEST(PoseInterpolationTest, FramesOutsideTheSpanOrAcrossAGapAreFlagged) {
  auto s = Track();
  s.erase(s.begin() + 5);  // sequence 5 lost
  const PoseTrack t(s);
  EXPECT_EQ(t.At(-0.001, {}).flag, "before_span");
  EXPECT_EQ(t.At(0.2, {}).flag, "after_span");
  const FramePose g = t.At(0.055, {});
  EXPECT_FALSE(g.ok);
  EXPECT_EQ(g.flag, "gap");
  InterpolationParams p;
  p.max_gap_s = 0.005;
  EXPECT_EQ(t.At(0.015, p).flag, "too_far_apart");
  EXPECT_TRUE(t.At(0.09, {}).ok);  // exactly the last latch
}

}  // namespace
}  // namespace povscan::sync
