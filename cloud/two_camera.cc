#include "cloud/two_camera.h"

#include <cmath>
#include <optional>

#include "cloud/triangulation.h"

namespace povscan::cloud {

TwoCameraParams LoadTwoCameraParams(const YamlNode& node) {
  TwoCameraParams p;
  YamlMap m(node);
  m.Get("enabled", &p.enabled);
  m.Get("tolerance_px", &p.tolerance_px, {0, 1000, false, true});
  m.Get("continuity_px", &p.continuity_px, {0, 1000, false, true});
  m.Get("keep_brighter_ratio", &p.keep_brighter_ratio, {1, 1000, true, true});
  m.Get("reselect", &p.reselect);
  m.Get("shadow_margin_mm", &p.shadow_margin_mm, {0, 1000, true, true});
  m.Finish();
  return p;
}

namespace {

// The other camera's stripe at fractional column u: the row interpolated between the two
// columns around it when both have a stripe that continues, else the nearer one's within half a
// column; and its peak.
std::optional<image_proc::StripeSample> StripeAt(const image_proc::StripeProfile& other,
                                                 double u,
                                                 const TwoCameraParams& p) {
  const int a = static_cast<int>(std::floor(u));
  const int w = static_cast<int>(other.size());
  if (a < 0 || a >= w) return std::nullopt;
  const bool va = other[a].valid, vb = a + 1 < w && other[a + 1].valid;
  const double t = u - a;
  if (va && vb && std::abs(other[a].v - other[a + 1].v) <= p.continuity_px) {
    image_proc::StripeSample s = other[a];
    s.v = (1 - t) * other[a].v + t * other[a + 1].v;
    s.peak = (1 - t) * other[a].peak + t * other[a + 1].peak;
    return s;
  }
  if (va && t <= 0.5) return other[a];
  if (vb && t >= 0.5) return other[a + 1];
  return std::nullopt;
}

// True if the light a camera rejected in the column nearest uv, where it keeps no stripe,
// contradicts a sample of peak `peak`: none lies within the tolerance of uv's row and some that
// may outweigh is brighter than keep_brighter_ratio x peak.
bool ContradictedByRejected(const image_proc::StripeProfile& kept,
                            const RejectedLight& light,
                            const Eigen::Vector2d& uv,
                            double peak,
                            const TwoCameraParams& params) {
  const double a = std::round(uv.x());
  if (!(a >= 0 && a < static_cast<double>(light.size()) && a < static_cast<double>(kept.size())))
    return false;
  const auto u = static_cast<size_t>(a);
  if (kept[u].valid) return false;
  bool brighter = false;
  for (const auto& s : light[u]) {
    if (std::abs(s.v - uv.y()) <= params.tolerance_px) return false;
    brighter = brighter || (s.may_outweigh && params.keep_brighter_ratio * peak < s.peak);
  }
  return brighter;
}

// The verdict of the other cameras of the frame on `sample`, seen by camera `cam` in column u:
// kContradicted if any sees the line at another row with a peak above 1 / keep_brighter_ratio of
// the sample's (its kept stripe, or where it keeps none the light it rejected), else kAgrees if
// any agrees, else kNoEvidence.
CrossVerdict JudgeSample(const Probe& probe,
                         const std::vector<image_proc::StripeProfile>& profiles,
                         const std::vector<RejectedLight>& rejected,
                         int cam,
                         double u,
                         const image_proc::StripeSample& sample,
                         const TwoCameraParams& params) {
  CrossVerdict verdict = CrossVerdict::kNoEvidence;
  if (!sample.valid) return verdict;
  const auto p_P = TriangulatePixel(probe, cam, u, sample.v);
  if (!p_P) return verdict;
  for (int other = 0; other < static_cast<int>(profiles.size()); ++other) {
    if (other == cam) continue;
    const Eigen::Vector2d uv = probe.cameras.at(other).Project(*p_P);
    const auto seen = StripeAt(profiles[other], uv.x(), params);
    if (!seen) {
      if (static_cast<size_t>(other) < rejected.size() &&
          ContradictedByRejected(profiles[other], rejected[other], uv, sample.peak, params))
        return CrossVerdict::kContradicted;
      continue;
    }
    if (std::abs(seen->v - uv.y()) <= params.tolerance_px)
      verdict = CrossVerdict::kAgrees;
    else if (sample.peak < params.keep_brighter_ratio * seen->peak)
      return CrossVerdict::kContradicted;
  }
  return verdict;
}

}  // namespace

std::vector<CrossVerdict> CrossCheck(const Probe& probe,
                                     const std::vector<image_proc::StripeProfile>& profiles,
                                     int cam,
                                     const TwoCameraParams& params) {
  return CrossCheck(probe, profiles, {}, cam, params);
}

std::vector<CrossVerdict> CrossCheck(const Probe& probe,
                                     const std::vector<image_proc::StripeProfile>& profiles,
                                     const std::vector<RejectedLight>& rejected,
                                     int cam,
                                     const TwoCameraParams& params) {
  const auto& mine = profiles.at(cam);
  std::vector<CrossVerdict> out(mine.size());
  for (size_t u = 0; u < mine.size(); ++u)
    out[u] = JudgeSample(probe, profiles, rejected, cam, static_cast<double>(u), mine[u], params);
  return out;
}

}  // namespace povscan::cloud
