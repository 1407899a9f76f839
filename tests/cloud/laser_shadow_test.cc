// The laser-shadow check (cloud/laser_shadow.h) on synthetic profiles of the paper probe: a flat
// surface at 150 mm that camera 1 sees and both cameras confirm; in some columns camera 0 reports
// a line 3 mm beyond it (an in-plane ghost) or 3 mm before it (an off-plane ghost).

#include "cloud/laser_shadow.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/test_utilities/flat_profile.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using image_proc::StripeProfile;
using test::FlatProfile;

struct Frame {
  std::vector<StripeProfile> profiles;
  std::vector<std::vector<CrossVerdict>> verdicts;
  // Camera 0 sees the surface except columns [a, b), where it reports depth `z`; camera 1 sees
  // the surface, confirmed everywhere (`confirmed`) or nowhere.
  Frame(const Probe& p, int a, int b, double z, bool confirmed = true) {
    profiles = {FlatProfile(p, 0, 150, 0.3), FlatProfile(p, 1, 150, 0.3)};
    const StripeProfile other = FlatProfile(p, 0, z, 0.3);
    for (int u = a; u < b; ++u) profiles[0][u] = other[u];
    verdicts.assign(2, {});
    for (int c = 0; c < 2; ++c) {
      verdicts[c].assign(profiles[c].size(), CrossVerdict::kNoEvidence);
      for (size_t u = 0; u < profiles[c].size(); ++u)
        if (c == 1 && confirmed) verdicts[c][u] = CrossVerdict::kAgrees;
    }
  }
};

TEST(LaserShadowTest, APointBehindTheConfirmedSurfaceIsShadowed) {
  const Probe p = test::PaperProbe();
  const Frame f(p, 200, 210, 153);
  const auto shadowed = LaserShadowed(p, f.profiles, f.verdicts, {});
  for (int u = 200; u < 210; ++u) EXPECT_TRUE(shadowed[0][u]) << u;
  size_t others = 0;
  for (int c = 0; c < 2; ++c)
    for (size_t u = 0; u < shadowed[c].size(); ++u)
      others += shadowed[c][u] && !(c == 0 && u >= 200 && u < 210);
  EXPECT_EQ(others, 0u) << "no point on the surface itself is shadowed";
}

TEST(LaserShadowTest, APointInFrontOrWithinTheMarginOrBehindAnUnconfirmedSurfaceStays) {
  const Probe p = test::PaperProbe();
  auto any = [&](const Frame& f, const TwoCameraParams& params) {
    size_t n = 0;
    for (const auto& cam : LaserShadowed(p, f.profiles, f.verdicts, params))
      for (bool s : cam) n += s;
    return n;
  };
  EXPECT_EQ(any(Frame(p, 200, 210, 147), {}), 0u);    // in front: it would shadow the surface
  EXPECT_EQ(any(Frame(p, 200, 210, 150.8), {}), 0u);  // within the 1 mm margin
  EXPECT_EQ(any(Frame(p, 200, 210, 153, /*confirmed=*/false), {}), 0u);
  TwoCameraParams off;
  off.shadow_margin_mm = 0;
  EXPECT_EQ(any(Frame(p, 200, 210, 153), off), 0u);
  TwoCameraParams wide;
  wide.shadow_margin_mm = 5;
  EXPECT_EQ(any(Frame(p, 200, 210, 153), wide), 0u);
}

}  // namespace
}  // namespace povscan::cloud
