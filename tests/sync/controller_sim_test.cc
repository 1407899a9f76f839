#include "sync/controller_sim.h"

#include <cmath>
#include <future>

#include "sync/latching_server.h"
#include "sync/pose_interpolation.h"
#include "sync/spsc_ring.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::sync {
namespace {

// The probe moving along +x at 100 mm/s, 200 mm up, looking down.
RigidTransform Linear(double t) { return ToTransform({100 * t, 0, 200, 0, 180, 0}); }

std::vector<double> Triggers(double rate, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(0.1 + i / rate);
  return t;
}

TEST(ControllerSimTest, InterruptLatchesEveryPulseWithinOneMillisecond) {
  ControllerParams p;
  const auto trig = Triggers(100, 500);
  const auto latches = ComputeLatches(Linear, trig, p);
  ASSERT_EQ(latches.size(), trig.size());
  for (size_t i = 0; i < trig.size(); ++i) {
    EXPECT_GE(latches[i].true_time_s, trig[i]);
    EXPECT_LE(latches[i].true_time_s, trig[i] + 1e-3);
    // The V+ timer has 1 ms resolution.
    EXPECT_NEAR(latches[i].timestamp_s * 1000, std::round(latches[i].timestamp_s * 1000), 1e-6);
    EXPECT_LE(latches[i].timestamp_s, latches[i].true_time_s);
    EXPECT_GT(latches[i].timestamp_s, latches[i].true_time_s - 1e-3);
  }
}

TEST(ControllerSimTest, ReactLatchesOncePerMajorCycleWithEdges) {
  ControllerParams p;
  p.mode = LatchMode::kReact;
  const auto trig = Triggers(100, 400);  // 10 ms apart: some cycles see two edges
  const auto latches = ComputeLatches(Linear, trig, p);
  // 400 pulses over 3.99 s and 16 ms cycles: about 250 cycles, each with at least one edge.
  EXPECT_NEAR(static_cast<double>(latches.size()), 3.99 / 0.016, 2);
  for (size_t i = 1; i < latches.size(); ++i)
    EXPECT_NEAR(std::fmod(latches[i].true_time_s - latches[0].true_time_s + 1e-9, 0.016), 0, 1e-7);
}

TEST(ControllerSimTest, SigMissesShortPulses) {
  ControllerParams p;
  p.mode = LatchMode::kSig;
  p.pulse_ms = 1;
  const auto trig = Triggers(100, 2000);
  const auto latches = ComputeLatches(Linear, trig, p);
  // A 1 ms pulse is seen by a 16 ms poll with probability of about 1/16 per check.
  EXPECT_LT(latches.size(), trig.size() / 5);
  EXPECT_GT(latches.size(), 0u);
  p.pulse_ms = 20;  // longer than the cycle: never missed, and held across checks
  const auto long_pulses = ComputeLatches(Linear, Triggers(25, 100), p);
  EXPECT_EQ(long_pulses.size(), 100u);
}

TEST(ControllerSimTest, EndToEndOverLoopback) {
  const auto dir = test::TempDir("e2e");
  LatchServerParams sp;
  sp.out_csv = dir / "latched.csv";
  LatchingServer server(sp);
  auto session = std::async(std::launch::async, [&] { return server.ServeOne(); });
  ControllerParams p;
  p.time_scale = 50;  // paced, 50x real time
  const auto trig = Triggers(150, 300);
  const ControllerStats cs = RunController(Linear, trig, p, "127.0.0.1", server.port());
  const SessionSummary s = session.get();
  EXPECT_EQ(cs.triggers, 300u);
  EXPECT_EQ(cs.latched, 300u);
  EXPECT_EQ(cs.overflows, 0u);
  EXPECT_EQ(cs.sent, 300u);
  EXPECT_EQ(s.stats.packets, 300u);
  EXPECT_TRUE(s.stats.fin);
  EXPECT_TRUE(s.stats.gaps.empty());
  // Interpolating the latched track at the trigger times gives the true pose to within the
  // timestamp quantisation: 1 ms at 100 mm/s = 0.1 mm.
  const PoseTrack track(ReadLatchCsv(s.csv));
  InterpolationParams ip;
  int checked = 0;
  for (double t : trig) {
    const FramePose f = track.At(t, ip);
    if (!f.ok) continue;
    ++checked;
    EXPECT_LT((f.X.translation() - Linear(t).translation()).norm(), 0.1 + 1e-9);
  }
  EXPECT_GT(checked, 290);
}

TEST(ControllerSimTest, FullRingDropsAndCounts) {
  SpscRing<int> ring(3);
  EXPECT_TRUE(ring.TryPush(1));
  EXPECT_TRUE(ring.TryPush(2));
  EXPECT_TRUE(ring.TryPush(3));
  EXPECT_FALSE(ring.TryPush(4));
  EXPECT_EQ(ring.overflows(), 1u);
  EXPECT_EQ(*ring.TryPop(), 1);
  EXPECT_TRUE(ring.TryPush(5));
  EXPECT_EQ(*ring.TryPop(), 2);
  EXPECT_EQ(*ring.TryPop(), 3);
  EXPECT_EQ(*ring.TryPop(), 5);
  EXPECT_FALSE(ring.TryPop());
}

TEST(ControllerSimTest, RingKeepsOrderAcrossThreads) {
  SpscRing<int> ring(64);
  constexpr int kN = 200000;
  std::thread producer([&] {
    for (int i = 0; i < kN; ++i)
      while (!ring.TryPush(i)) std::this_thread::yield();
  });
  int expected = 0;
  while (expected < kN) {
    if (auto v = ring.TryPop()) {
      ASSERT_EQ(*v, expected);
      ++expected;
    }
  }
  producer.join();
}

}  // namespace
}  // namespace povscan::sync
