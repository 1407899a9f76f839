#include "cloud/two_camera.h"

#include <cmath>

#include "core/error.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using test::PaperProbe;

// The profile camera `cam` sees of a flat surface at depth z (probe frame): in every column the
// row whose laser-plane point lies at z, found by bisection.
image_proc::StripeProfile FlatProfile(const Probe& probe, int cam, double z) {
  const CameraModel& c = probe.cameras.at(cam);
  image_proc::StripeProfile prof(c.width);
  auto depth = [&](int u, double v) {
    Eigen::Vector3d p;
    return probe.PixelToLaserPlane(cam, u, v, &p) ? p.z() : std::nan("");
  };
  for (int u = 0; u < c.width; ++u)
    for (double v = 0; v + 1 < c.height; v += 1) {
      const double a = depth(u, v) - z, b = depth(u, v + 1) - z;
      if (!(a * b <= 0)) continue;
      double lo = v, hi = v + 1;
      for (int i = 0; i < 50; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((depth(u, mid) - z) * a > 0 ? lo : hi) = mid;
      }
      prof[u] = {0.5 * (lo + hi), true, 0.4, 0.4};
      break;
    }
  return prof;
}

TEST(TwoCameraTest, BothCamerasOnTheSameSurfaceAgree) {
  const Probe p = PaperProbe();
  const std::vector<image_proc::StripeProfile> prof = {FlatProfile(p, 0, 150),
                                                       FlatProfile(p, 1, 150)};
  for (int cam = 0; cam < 2; ++cam) {
    const auto v = CrossCheck(p, prof, cam, {});
    int agree = 0;
    for (size_t u = 0; u < v.size(); ++u) {
      EXPECT_NE(v[u], CrossVerdict::kContradicted) << "camera " << cam << " column " << u;
      agree += v[u] == CrossVerdict::kAgrees;
    }
    EXPECT_GT(agree, 400) << "camera " << cam;  // most of the 480 columns see the same line
  }
}

TEST(TwoCameraTest, APointTheOtherCameraSeesElsewhereIsContradicted) {
  const Probe p = PaperProbe();
  std::vector<image_proc::StripeProfile> prof = {FlatProfile(p, 0, 150), FlatProfile(p, 1, 150)};
  // Camera 0 reports columns 200-209 2 mm deeper (a wrong stripe); camera 1 sees the surface.
  const auto deeper = FlatProfile(p, 0, 152);
  for (int u = 200; u < 210; ++u) prof[0][u] = deeper[u];
  const auto v0 = CrossCheck(p, prof, 0, {});
  for (int u = 200; u < 210; ++u) EXPECT_EQ(v0[u], CrossVerdict::kContradicted) << u;
  EXPECT_EQ(v0[190], CrossVerdict::kAgrees);
  EXPECT_EQ(v0[220], CrossVerdict::kAgrees);
  // Within the tolerance the same disagreement is accepted.
  TwoCameraParams loose;
  loose.tolerance_px = 50;
  EXPECT_EQ(CrossCheck(p, prof, 0, loose)[205], CrossVerdict::kAgrees);
}

TEST(TwoCameraTest, OfTwoContradictingStripesTheClearlyDimmerOneIsRejected) {
  const Probe p = PaperProbe();
  std::vector<image_proc::StripeProfile> prof = {FlatProfile(p, 0, 150), FlatProfile(p, 1, 150)};
  // Camera 1 sees a dim stray line 2 mm deeper where camera 0 sees the surface brightly.
  const auto deeper = FlatProfile(p, 1, 152);
  for (int u = 200; u < 260; ++u) {
    prof[1][u] = deeper[u];
    prof[1][u].peak = 0.1;
  }
  const auto v1 = CrossCheck(p, prof, 1, {});
  for (int u = 205; u < 255; ++u) EXPECT_EQ(v1[u], CrossVerdict::kContradicted) << u;
  int kept = 0, contradicted = 0;  // camera 0's columns that project there stay
  for (auto v : CrossCheck(p, prof, 0, {})) {
    contradicted += v == CrossVerdict::kContradicted;
    kept += v == CrossVerdict::kAgrees;
  }
  EXPECT_EQ(contradicted, 0);
  EXPECT_GT(kept, 400);
}

TEST(TwoCameraTest, NoStripeInTheOtherCameraIsNoEvidence) {
  const Probe p = PaperProbe();
  std::vector<image_proc::StripeProfile> prof = {FlatProfile(p, 0, 150), FlatProfile(p, 1, 150)};
  for (auto& s : prof[1]) s.valid = false;  // camera 1 occluded everywhere
  const auto v0 = CrossCheck(p, prof, 0, {});
  for (auto v : v0) EXPECT_EQ(v, CrossVerdict::kNoEvidence);
}

// Camera 0's profile of a flat surface at depth z, all of it rejected: per column, the light.
RejectedLight AllRejected(const image_proc::StripeProfile& prof,
                          image_proc::StripeProfile* kept,
                          bool may_outweigh = true) {
  RejectedLight light(prof.size());
  for (size_t u = 0; u < prof.size(); ++u)
    if (prof[u].valid) light[u].push_back({prof[u].v, prof[u].peak, may_outweigh});
  for (auto& s : *kept) s.valid = false;
  return light;
}

TEST(TwoCameraTest, WhereTheOtherCameraKeepsNoStripeTheLightItRejectedJudges) {
  const Probe p = PaperProbe();
  // Camera 1 keeps a dim line 2 mm deeper than the surface; camera 0 saw the surface (peak 0.4)
  // but its checks rejected all of it.
  std::vector<image_proc::StripeProfile> prof = {FlatProfile(p, 0, 150), FlatProfile(p, 1, 152)};
  for (auto& s : prof[1]) s.peak = 0.1;
  const std::vector<RejectedLight> light = {AllRejected(FlatProfile(p, 0, 150), &prof[0]), {}};
  auto count = [&](const std::vector<RejectedLight>& l,
                   const std::vector<image_proc::StripeProfile>& pr) {
    int n = 0;
    for (auto v : CrossCheck(p, pr, l, 1, {})) n += v == CrossVerdict::kContradicted;
    return n;
  };
  EXPECT_EQ(count({}, prof), 0);       // no stripe kept: no evidence, as before
  EXPECT_GT(count(light, prof), 400);  // the rejected light contradicts most of the 480 columns
  // Rejected light at the sample's own row is no contradiction, nor light too dim to outweigh it.
  std::vector<image_proc::StripeProfile> same = {prof[0], FlatProfile(p, 1, 150)};
  for (auto& s : same[1]) s.peak = 0.1;
  EXPECT_EQ(count(light, same), 0);
  // Rejected light must be brighter than keep_brighter_ratio (1.25) times the sample: 0.11
  // against 0.1 is not enough (a kept stripe of 0.11 would contradict it), 0.13 is.
  for (double peak : {0.11, 0.13}) {
    auto dim = light;
    for (auto& column : dim[0])
      for (auto& s : column) s.peak = peak;
    EXPECT_EQ(count(dim, prof) > 400, peak > 0.125) << peak;
  }
  // Where camera 0 keeps a stripe, its kept stripe judges, not its rejected light.
  std::vector<image_proc::StripeProfile> kept = {FlatProfile(p, 0, 152), prof[1]};
  EXPECT_EQ(count(light, kept), 0);
  // Light too faint to trust (a contrast rejection) never outweighs a sample, but at the
  // sample's own row it clears it of brighter light elsewhere in the column.
  image_proc::StripeProfile none = prof[0];
  const RejectedLight faint = AllRejected(FlatProfile(p, 0, 150), &none, false);
  EXPECT_EQ(count({faint, {}}, prof), 0);
  const RejectedLight faint_here = AllRejected(FlatProfile(p, 0, 152), &none, false);
  RejectedLight both = light[0];
  for (size_t u = 0; u < both.size(); ++u)
    both[u].insert(both[u].end(), faint_here[u].begin(), faint_here[u].end());
  EXPECT_EQ(count({both, {}}, prof), 0);
}

TEST(TwoCameraTest, YamlParametersAreStrict) {
  const auto t = LoadTwoCameraParams(
      LoadYamlString("{ enabled: false, tolerance_px: 2, keep_brighter_ratio: 1.5 }"));
  EXPECT_FALSE(t.enabled);
  EXPECT_EQ(t.tolerance_px, 2);
  EXPECT_EQ(t.keep_brighter_ratio, 1.5);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ keep_brighter_ratio: 0.5 }")), Error);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ tolerance: 2 }")), Error);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ tolerance_px: -1 }")), Error);
  const auto d = LoadTwoCameraParams(LoadYamlString("{}"));
  EXPECT_TRUE(d.reselect);
  EXPECT_EQ(d.shadow_margin_mm, 1.0);
  const auto u = LoadTwoCameraParams(LoadYamlString("{ reselect: false, shadow_margin_mm: 0 }"));
  EXPECT_FALSE(u.reselect);
  EXPECT_EQ(u.shadow_margin_mm, 0);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ shadow_margin_mm: -1 }")), Error);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ shadow_margin_mm: .nan }")), Error);
  EXPECT_THROW(LoadTwoCameraParams(LoadYamlString("{ reselect: maybe }")), Error);
}

}  // namespace
}  // namespace povscan::cloud
