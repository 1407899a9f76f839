// Cross-camera selection (cloud/cross_selection.h) on synthetic profiles of the paper probe: a
// flat surface both cameras see, and in some columns of camera 0 a brighter wrong line chosen
// over the true one (as a ghost is), off the laser plane (only camera 0 sees it) or in it (both
// do, beyond the surface). The true candidate takes its place; nothing changes where the choice is
// the confirmed one nearest the laser or no candidate is confirmed.

#include "cloud/cross_selection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "cloud/triangulation.h"
#include "tests/test_utilities/flat_profile.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::cloud {
namespace {

using image_proc::RejectReason;
using image_proc::StripeProfile;
using image_proc::StripeSample;
using test::FlatProfile;

// Camera 0's image as the robust reconstruction leaves it: columns [a, b) chose a stripe at depth
// `wrong_z` (brighter) and passed over the true one at 150 mm; the errors are the depth offsets.
struct Camera0 {
  StripeProfile profile;
  PointCloud points;
  std::vector<double> errors;
  RejectedPoints rejected;
  PassedOver passed_over;

  Camera0(const Probe& p, int a, int b, double wrong_z, bool true_candidate = true) {
    const StripeProfile truth = FlatProfile(p, 0, 150, 0.1),
                        wrong = FlatProfile(p, 0, wrong_z, 0.6);
    profile = truth;
    passed_over.resize(profile.size());
    for (int u = a; u < b; ++u) {
      profile[u] = wrong[u];
      if (!true_candidate) continue;
      passed_over[u].push_back(truth[u]);
      rejected.Add(*MakePoint(p, 0, RigidTransform::Identity(), 0, u, truth[u]),
                   RejectReason::kNotSelected);
      rejected.errors.push_back(0.0);
    }
    for (int u = 0; u < static_cast<int>(profile.size()); ++u) {
      if (!profile[u].valid) continue;
      points.push_back(*MakePoint(p, 0, RigidTransform::Identity(), 0, u, profile[u]));
      errors.push_back(u >= a && u < b ? wrong_z - 150 : 0.0);
    }
  }
  ImageStripe View() { return {0, &passed_over, &profile, &points, &errors, &rejected}; }
  CandidateSets Sets() const { return CandidateSetsOf(profile, passed_over); }
};

// Camera 1's candidate sets: the surface at 150 mm, and optionally a second line at depth z.
CandidateSets Camera1(const Probe& p, std::optional<double> z = std::nullopt) {
  CandidateSets sets = CandidateSetsOf(FlatProfile(p, 1, 150, 0.1), {});
  if (z) {
    const StripeProfile second = FlatProfile(p, 1, *z, 0.6);
    for (size_t u = 0; u < sets.size(); ++u)
      if (second[u].valid) sets[u].insert(sets[u].begin(), second[u]);
  }
  return sets;
}

// A ghost off the laser plane: camera 0 took a line 3 mm nearer that camera 1 does not see.
TEST(CrossSelectionTest, TheOtherCameraChoosesTheTrueCandidateOverAnUnconfirmedOne) {
  const Probe p = test::PaperProbe();
  Camera0 c0(p, 200, 230, 147);
  const auto changed = ReselectByOtherCameras(p, {c0.Sets(), Camera1(p)}, {}, c0.View());
  ASSERT_EQ(changed.size(), 30u);
  EXPECT_EQ(changed.front(), 200);
  EXPECT_EQ(changed.back(), 229);
  const StripeProfile truth = FlatProfile(p, 0, 150, 0.1);
  for (int u = 200; u < 230; ++u) EXPECT_EQ(c0.profile[u].v, truth[u].v) << u;
  // Every kept point is the true one now; the wrong ones are rejected by the other camera.
  ASSERT_EQ(c0.points.size(), c0.errors.size());
  for (double e : c0.errors) EXPECT_EQ(e, 0.0);
  for (const CloudPoint& q : c0.points) EXPECT_NEAR(q.p_W.z(), 150, 1e-6) << q.column;
  ASSERT_EQ(c0.rejected.points.size(), 30u);
  for (size_t k = 0; k < 30; ++k) {
    EXPECT_EQ(c0.rejected.reasons[k], static_cast<uint8_t>(RejectReason::kTwoCamera));
    EXPECT_EQ(c0.rejected.errors[k], -3.0);
    EXPECT_NEAR(c0.rejected.points[k].p_W.z(), 147, 1e-6);
  }
}

// A ghost in the laser plane (a mirror across the sheet): both cameras see it 3 mm beyond the
// surface, so both candidates are confirmed, and the one nearer the laser is the surface.
TEST(CrossSelectionTest, OfTwoConfirmedCandidatesTheOneNearerTheLaserIsKept) {
  const Probe p = test::PaperProbe();
  Camera0 c0(p, 200, 230, 153);
  const auto changed = ReselectByOtherCameras(p, {c0.Sets(), Camera1(p, 153)}, {}, c0.View());
  EXPECT_EQ(changed.size(), 30u);
  for (double e : c0.errors) EXPECT_EQ(e, 0.0);
  // The same with the surface chosen and the ghost passed over: nothing changes.
  Camera0 right(p, 0, 0, 150);
  right.passed_over[210] = {FlatProfile(p, 0, 153, 0.6)[210]};
  right.rejected.Add(
      *MakePoint(p, 0, RigidTransform::Identity(), 0, 210, right.passed_over[210][0]),
      RejectReason::kNotSelected);
  right.rejected.errors.push_back(3.0);
  EXPECT_TRUE(ReselectByOtherCameras(p, {right.Sets(), Camera1(p, 153)}, {}, right.View()).empty());
}

TEST(CrossSelectionTest, NothingChangesWithoutAConfirmedAlternative) {
  const Probe p = test::PaperProbe();
  // No candidate passed over: the wrong choice stays (the contradiction check rejects it later).
  Camera0 none(p, 200, 230, 147, /*true_candidate=*/false);
  const size_t kept = none.points.size();
  EXPECT_TRUE(ReselectByOtherCameras(p, {none.Sets(), Camera1(p)}, {}, none.View()).empty());
  EXPECT_EQ(none.points.size(), kept);
  // Camera 1 sees only the nearer line: the choice is the one confirmed, nothing changes.
  Camera0 confirmed(p, 200, 230, 147);
  const CandidateSets only_near = CandidateSetsOf(FlatProfile(p, 1, 147, 0.6), {});
  EXPECT_TRUE(
      ReselectByOtherCameras(p, {confirmed.Sets(), only_near}, {}, confirmed.View()).empty());
  EXPECT_EQ(confirmed.rejected.reasons[0], static_cast<uint8_t>(RejectReason::kNotSelected));
  // Camera 1 sees nothing (occluded): no evidence either way, nothing changes.
  Camera0 blind(p, 200, 230, 147);
  const CandidateSets nothing(p.cameras[1].width);
  EXPECT_TRUE(ReselectByOtherCameras(p, {blind.Sets(), nothing}, {}, blind.View()).empty());
}

TEST(CrossSelectionTest, AChoiceThatGaveNoPointIsReplacedByTheConfirmedOne) {
  const Probe p = test::PaperProbe();
  Camera0 c0(p, 200, 201, 147);
  // Column 200's chosen sample gave no point (as outside the range would): drop it.
  for (size_t k = 0; k < c0.points.size(); ++k)
    if (c0.points[k].column == 200) {
      c0.points.erase(c0.points.begin() + static_cast<std::ptrdiff_t>(k));
      c0.errors.erase(c0.errors.begin() + static_cast<std::ptrdiff_t>(k));
      break;
    }
  const size_t kept = c0.points.size();
  const auto changed = ReselectByOtherCameras(p, {c0.Sets(), Camera1(p)}, {}, c0.View());
  ASSERT_EQ(changed, std::vector<int>{200});
  EXPECT_EQ(c0.points.size(), kept + 1);
  EXPECT_EQ(c0.points.back().column, 200);
  EXPECT_EQ(c0.errors.size(), c0.points.size());
  EXPECT_TRUE(c0.rejected.points.empty());
  EXPECT_TRUE(c0.rejected.errors.empty());
}

}  // namespace
}  // namespace povscan::cloud
