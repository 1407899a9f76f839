// Coverage against the truth on scenes whose answer is known, and redundant-point removal.

#include "planner/coverage.h"

#include <gmock/gmock.h>

#include <cmath>
#include <fstream>

#include "core/error.h"
#include "robot/scan_path.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::planner {
namespace {

using Eigen::Vector3d;

cloud::PointCloud PointsAt(const std::vector<SurfaceSample>& s, double dz, bool keep_half) {
  cloud::PointCloud c;
  for (size_t i = 0; i < s.size(); ++i) {
    if (keep_half && s[i].p.x() >= 0) continue;
    cloud::CloudPoint q;
    q.p_W = s[i].p + Vector3d(0, 0, dz);
    q.intensity = 0.5f;
    c.push_back(q);
  }
  return c;
}

TEST(CoverageTest, FlatPlateIsAllScannableAndCoveredByItsOwnPoints) {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-30, -20, 0}, {30, 20, 10}});
  const RayCaster truth(w);
  CoverageParams p;
  p.sample_step_mm = 1;
  auto s = SampleScannableSurface(truth, test::PaperProbe(), {-20, -10}, {20, 10}, 150, p);
  ASSERT_EQ(s.size(), 40u * 20u);
  for (const auto& x : s) {
    EXPECT_NEAR(x.p.z(), 10, 1e-9);
    EXPECT_TRUE(x.scannable);
  }
  // Points 0.2 mm off the samples: covered at 0.3 mm, not at 0.1 mm.
  auto r = MeasureCoverage(PointsAt(s, 0.2, false), 0.3, &s);
  EXPECT_EQ(r.covered, s.size());
  EXPECT_DOUBLE_EQ(r.Fraction(), 1.0);
  r = MeasureCoverage(PointsAt(s, 0.2, false), 0.1, &s);
  EXPECT_EQ(r.covered, 0u);
  // Only the half x < 0 measured: exactly half covered.
  r = MeasureCoverage(PointsAt(s, 0, true), 0.3, &s);
  EXPECT_EQ(r.covered, s.size() / 2);
  EXPECT_DOUBLE_EQ(r.Fraction(), 0.5);
}

// Points added in batches, as a scan streams them, cover exactly the samples a point within the
// tolerance covers: each sample is checked against the nearest point by brute force.
TEST(CoverageTest, StreamedPointsCoverWhatTheWholeCloudCovers) {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-30, -20, 0}, {30, 20, 10}});
  w.parts.push_back(SphereSolid{{0, 0, 10}, 6});
  const RayCaster truth(w);
  CoverageParams p;
  p.sample_step_mm = 0.7;
  const auto samples =
      SampleScannableSurface(truth, test::PaperProbe(), {-12, -8}, {12, 8}, 150, p);
  // Scattered points near some samples: a deterministic pseudo-random pattern.
  cloud::PointCloud cloud;
  uint64_t x = 12345;
  auto next = [&] { return (x = x * 6364136223846793005ull + 1442695040888963407ull) >> 11; };
  for (size_t i = 0; i < samples.size(); i += 3) {
    cloud::CloudPoint q;
    q.p_W = samples[i].p + Vector3d(0.4 * ((next() % 1000) / 1000.0 - 0.5),
                                    0.4 * ((next() % 1000) / 1000.0 - 0.5),
                                    (next() % 1000) / 1000.0 - 0.5);
    cloud.push_back(q);
  }
  CoverageAccumulator acc(samples, 0.3);
  for (size_t i = 0; i < cloud.size(); i += 17)
    acc.Add(cloud::PointCloud(cloud.begin() + i, cloud.begin() + std::min(cloud.size(), i + 17)));
  size_t expected = 0, covered = 0;
  for (size_t k = 0; k < samples.size(); ++k) {
    bool near = false;
    for (const auto& q : cloud) near = near || (q.p_W - samples[k].p).norm() <= 0.3;
    EXPECT_EQ(acc.samples()[k].covered, near) << k;
    expected += near && samples[k].scannable;
    covered += acc.samples()[k].covered && samples[k].scannable;
  }
  EXPECT_EQ(acc.Result().covered, expected);
  EXPECT_EQ(covered, expected);
  EXPECT_GT(expected, samples.size() / 10);  // the test covers something...
  EXPECT_LT(expected, samples.size());       // ...but not everything
  auto whole = samples;
  const auto r = MeasureCoverage(cloud, 0.3, &whole);
  EXPECT_EQ(r.covered, acc.Result().covered);
  EXPECT_EQ(r.scannable, acc.Result().scannable);
}

TEST(CoverageTest, NarrowDeepSlotFloorIsNotScannable) {
  // A 4 mm wide, 60 mm deep slot along y. Its floor is scannable only with passes along y: the
  // laser comes straight down the slot and the cameras, 59 mm fore and aft along y_P, look down
  // its length. A cap over the middle then hides the floor from every admissible pose.
  Workpiece w;
  w.parts.push_back(BoxSolid{{-40, -40, 0}, {40, 40, 5}});
  w.parts.push_back(BoxSolid{{-40, -40, 5}, {-2, 40, 65}});
  w.parts.push_back(BoxSolid{{2, -40, 5}, {40, 40, 65}});
  const RayCaster truth(w);
  CoverageParams p;
  p.sample_step_mm = 1;
  auto s = SampleScannableSurface(truth, test::PaperProbe(), {-10, -10}, {10, 10}, 150, p);
  int floor = 0, floor_scannable = 0, top = 0, top_scannable = 0;
  for (const auto& x : s) {
    if (x.p.z() < 6) {
      ++floor;
      floor_scannable += x.scannable;
    } else {
      ++top;
      top_scannable += x.scannable;
    }
  }
  EXPECT_EQ(floor, 4 * 20);
  EXPECT_EQ(top_scannable, top);
  EXPECT_EQ(floor_scannable, floor);
  w.parts.push_back(BoxSolid{{-2, -30, 60}, {2, 30, 65}});
  const RayCaster capped(w);
  auto c = SampleScannableSurface(capped, test::PaperProbe(), {-10, -10}, {10, 10}, 150, p);
  for (const auto& x : c) EXPECT_TRUE(x.p.z() > 6 || !x.scannable) << x.p.transpose();
}

TEST(CoverageTest, MapIsWritten) {
  std::vector<SurfaceSample> s(3);
  s[0].p = {0, 0, 0};
  s[0].scannable = true;
  s[0].covered = true;
  s[1].p = {1, 0, 0};
  s[1].scannable = true;
  s[2].p = {2, 0, 0};
  const auto dir = test::TempDir("coverage_map");
  WriteCoverageMap(s, 1, dir / "map.png");
  EXPECT_TRUE(std::filesystem::exists(dir / "map.png"));
  EXPECT_THROW(WriteCoverageMap({}, 1, dir / "none.png"), Error);
}

TEST(RedundancyTest, KeepsTheBestPointPerCell) {
  // Two passes measured the same flat patch: one with the laser straight above (good), one at a
  // grazing 70 degrees (poor). One point per 1 mm cell survives, from the good pass.
  cloud::PointCloud c;
  const std::vector<Vector3d> origins = {{0, 0, 150}, {140, 0, 51}};
  for (int f = 0; f < 2; ++f)
    for (double x = 0.25; x < 10; x += 0.5)
      for (double y = 0.25; y < 10; y += 0.5) {
        cloud::CloudPoint q;
        q.p_W = {x, y, 0.001 * f};
        q.frame = f;
        q.intensity = 0.6f;
        c.push_back(q);
      }
  const size_t before = c.size();
  const size_t removed = RemoveRedundant(1.0, test::PaperProbe(), origins, &c);
  EXPECT_EQ(c.size(), 100u);
  EXPECT_EQ(removed, before - 100);
  for (const auto& q : c) EXPECT_EQ(q.frame, 0u);
  cloud::PointCloud bad = c;
  bad[0].frame = 7;
  EXPECT_THROW(RemoveRedundant(1.0, test::PaperProbe(), origins, &bad), Error);
}

// One view of the point c on the plane z = c.z: camera 0's pixel (240, v) on a probe tilted by
// `tilt_deg` about its motion, placed so that the pixel's laser-plane point is c; the stripe
// found `dv` rows off, so the point it reconstructs is off the plane by a known error.
struct SyntheticView {
  cloud::CloudPoint q;
  Vector3d origin;
  double error{0};  ///< Distance of q from the plane.
};

SyntheticView ViewOf(const Probe& probe, const Vector3d& c, double v, double tilt_deg, double dv) {
  Vector3d p_P, p_off;
  EXPECT_TRUE(probe.PixelToLaserPlane(0, 240, v, &p_P));
  EXPECT_TRUE(probe.PixelToLaserPlane(0, 240, v + dv, &p_off));
  RigidTransform X = robot::ProbePoseAlong({0, 0}, {0, 1}, 0, tilt_deg);
  X.translation() = c - X.linear() * p_P;
  SyntheticView s;
  s.q.p_W = X * p_off;
  s.q.column = 240;
  s.q.row = static_cast<float>(v + dv);
  s.q.intensity = 0.5f;
  s.origin = X.translation();
  s.error = std::abs(s.q.p_W.z() - c.z());
  return s;
}

// Keeps one of the views of the same spot, in the order given; returns the row of the kept one.
float Kept(const Probe& probe, const std::vector<SyntheticView>& views) {
  cloud::PointCloud cloud;
  std::vector<Vector3d> origins;
  for (const auto& v : views) {
    cloud.push_back(v.q);
    cloud.back().frame = static_cast<uint32_t>(origins.size());
    origins.push_back(v.origin);
  }
  EXPECT_EQ(RemoveRedundant(1.0, probe, origins, &cloud), views.size() - 1);
  return cloud.at(0).row;
}

TEST(RedundancyTest, KeepsTheViewWithTheSmallerErrorInEitherOrder) {
  // The same stripe error (0.3 rows) seen from near range and from far range: far range turns it
  // into about seven times the error. The near view is kept whichever arrives first.
  const Probe probe = test::PaperProbe();
  const Vector3d c(0.5, 0.5, 0.5);
  const SyntheticView near = ViewOf(probe, c, 60, 0, 0.3);
  const SyntheticView far = ViewOf(probe, c, 600, 0, 0.3);
  ASSERT_LT(near.error, far.error / 4);
  EXPECT_EQ(Kept(probe, {near, far}), near.q.row);
  EXPECT_EQ(Kept(probe, {far, near}), near.q.row);
  // At the same range the view straight down beats one tilted 50 degrees (its stripe is 1.6 times
  // wider on the surface), and the brighter stripe beats the dimmer one, in either order.
  SyntheticView tilted = ViewOf(probe, c, 60.25, 50, 0.3);
  EXPECT_EQ(Kept(probe, {near, tilted}), near.q.row);
  EXPECT_EQ(Kept(probe, {tilted, near}), near.q.row);
  SyntheticView dim = ViewOf(probe, c, 60.25, 0, 0.3);
  dim.q.intensity = 0.2f;
  EXPECT_EQ(Kept(probe, {near, dim}), near.q.row);
  EXPECT_EQ(Kept(probe, {dim, near}), near.q.row);
  // Two views of nearly the same error: the same one is kept whichever comes first.
  SyntheticView twin = near;
  twin.q.p_W.x() += 0.01;
  EXPECT_EQ(Kept(probe, {near, twin}), Kept(probe, {twin, near}));
}

}  // namespace
}  // namespace povscan::planner
