#include "cloud/cross_selection.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <optional>

#include "cloud/triangulation.h"

namespace povscan::cloud {

namespace {

constexpr size_t kNone = std::numeric_limits<size_t>::max();
constexpr auto kNotSelected = static_cast<uint8_t>(image_proc::RejectReason::kNotSelected);

// True if a candidate of `other` at fractional column u (rows interpolated between the columns
// around u where a candidate continues, else the nearer column's) lies within tolerance of row v.
bool AnyCandidateAt(const CandidateSets& other, double u, double v, const TwoCameraParams& p) {
  const int a = static_cast<int>(std::floor(u));
  const int w = static_cast<int>(other.size());
  if (a < -1 || a >= w) return false;
  const double t = u - a;
  static const std::vector<image_proc::StripeSample> kEmpty;
  const auto& ca = a >= 0 ? other[a] : kEmpty;
  const auto& cb = a + 1 < w ? other[a + 1] : kEmpty;
  auto continues = [&](const image_proc::StripeSample& s,
                       const std::vector<image_proc::StripeSample>& next) {
    for (const auto& n : next)
      if (std::abs(n.v - s.v) <= p.continuity_px) return &n;
    return static_cast<const image_proc::StripeSample*>(nullptr);
  };
  for (const auto& s : ca) {
    const auto* n = continues(s, cb);
    const double row = n ? (1 - t) * s.v + t * n->v : s.v;
    if ((n || t <= 0.5) && std::abs(row - v) <= p.tolerance_px) return true;
  }
  for (const auto& s : cb)
    if (t >= 0.5 && !continues(s, ca) && std::abs(s.v - v) <= p.tolerance_px) return true;
  return false;
}

// The index in `r` of the passed-over candidate `s` of column u (its point holds the row as a
// float), or kNone when it did not triangulate within the range.
size_t RejectedIndex(const RejectedPoints& r, size_t u, const image_proc::StripeSample& s) {
  for (size_t k = 0; k < r.points.size(); ++k)
    if (r.reasons[k] == kNotSelected && r.points[k].column == u &&
        r.points[k].row == static_cast<float>(s.v))
      return k;
  return kNone;
}

// Of column u's candidates (the chosen first), the confirmed one nearest O; nullopt if none is.
std::optional<size_t> NearestConfirmed(const Probe& probe,
                                       const std::vector<CandidateSets>& frame,
                                       const TwoCameraParams& params,
                                       int cam,
                                       size_t u,
                                       const std::vector<image_proc::StripeSample>& candidates) {
  std::optional<size_t> best;
  double best_range = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < candidates.size(); ++k) {
    const auto p_P = TriangulatePixel(probe, cam, static_cast<double>(u), candidates[k].v);
    if (!p_P || p_P->norm() >= best_range) continue;
    if (!ConfirmedByOtherCameras(probe, frame, cam, static_cast<double>(u), candidates[k], params))
      continue;
    best = k;
    best_range = p_P->norm();
  }
  return best;
}

}  // namespace

CandidateSets CandidateSetsOf(const image_proc::StripeProfile& chosen,
                              const PassedOver& passed_over) {
  CandidateSets sets(chosen.size());
  for (size_t u = 0; u < chosen.size(); ++u) {
    if (chosen[u].valid) sets[u].push_back(chosen[u]);
    if (u < passed_over.size())
      sets[u].insert(sets[u].end(), passed_over[u].begin(), passed_over[u].end());
  }
  return sets;
}

bool ConfirmedByOtherCameras(const Probe& probe,
                             const std::vector<CandidateSets>& frame,
                             int cam,
                             double u,
                             const image_proc::StripeSample& sample,
                             const TwoCameraParams& params) {
  const auto p_P = TriangulatePixel(probe, cam, u, sample.v);
  if (!p_P) return false;
  for (int other = 0; other < static_cast<int>(frame.size()); ++other) {
    if (other == cam) continue;
    const Eigen::Vector2d uv = probe.cameras.at(other).Project(*p_P);
    if (AnyCandidateAt(frame[other], uv.x(), uv.y(), params)) return true;
  }
  return false;
}

std::vector<int> ReselectByOtherCameras(const Probe& probe,
                                        const std::vector<CandidateSets>& frame,
                                        const TwoCameraParams& params,
                                        const ImageStripe& im) {
  auto& profile = *im.profile;
  auto& points = *im.points;
  auto& errors = *im.errors;
  RejectedPoints& r = *im.rejected;
  const bool judged = !r.errors.empty();  // with the truth: one error per point, both lists
  std::vector<size_t> kept(profile.size(), kNone);
  for (size_t k = 0; k < points.size(); ++k)
    if (points[k].column < profile.size()) kept[points[k].column] = k;
  std::vector<int> changed;
  std::vector<size_t> drop;  // rejected points that became kept with no point to take their place
  for (size_t u = 0; u < profile.size() && u < im.passed_over->size(); ++u) {
    if (!profile[u].valid || (*im.passed_over)[u].empty()) continue;
    std::vector<image_proc::StripeSample> candidates = {profile[u]};
    candidates.insert(candidates.end(), (*im.passed_over)[u].begin(), (*im.passed_over)[u].end());
    const auto best = NearestConfirmed(probe, frame, params, im.camera, u, candidates);
    if (!best || *best == 0) continue;
    const size_t a = RejectedIndex(r, u, candidates[*best]);
    if (a == kNone) continue;
    profile[u] = candidates[*best];
    changed.push_back(static_cast<int>(u));
    if (kept[u] == kNone) {  // the chosen sample gave no point: the alternative adds one
      points.push_back(r.points[a]);
      if (judged) errors.push_back(r.errors[a]);
      drop.push_back(a);
      continue;
    }
    std::swap(points[kept[u]], r.points[a]);
    if (judged) std::swap(errors[kept[u]], r.errors[a]);
    r.reasons[a] = static_cast<uint8_t>(image_proc::RejectReason::kTwoCamera);
  }
  std::sort(drop.begin(), drop.end(), std::greater<>());
  for (size_t a : drop) {
    r.points.erase(r.points.begin() + static_cast<std::ptrdiff_t>(a));
    r.reasons.erase(r.reasons.begin() + static_cast<std::ptrdiff_t>(a));
    if (!r.errors.empty()) r.errors.erase(r.errors.begin() + static_cast<std::ptrdiff_t>(a));
  }
  return changed;
}

}  // namespace povscan::cloud
