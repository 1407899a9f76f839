#include "cloud/laser_shadow.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "cloud/triangulation.h"

namespace povscan::cloud {

namespace {

// A point of the laser plane in polar coordinates about O: the angle in the plane and the range.
struct Polar {
  double angle{0}, range{0};
};

// The laser angle (from +z_P towards +x_P, about y_P) and range of the sample in column u.
std::optional<Polar> PolarOf(const Probe& probe,
                             int cam,
                             size_t u,
                             const image_proc::StripeSample& s) {
  if (!s.valid) return std::nullopt;
  const auto p = TriangulatePixel(probe, cam, static_cast<double>(u), s.v);
  if (!p) return std::nullopt;
  return Polar{std::atan2(p->x(), p->z()), p->norm()};
}

// A piece of confirmed surface between two neighbouring columns, `a` at the smaller angle.
struct Segment {
  Polar a, b;
};

// The confirmed surface of one camera's profile: segments between neighbouring confirmed columns
// that continue (rows within continuity_px).
void AddSegments(const Probe& probe,
                 int cam,
                 const image_proc::StripeProfile& prof,
                 const std::vector<CrossVerdict>& verdict,
                 const TwoCameraParams& params,
                 std::vector<Segment>* out) {
  auto confirmed = [&](size_t u) {
    return u < verdict.size() && prof[u].valid && verdict[u] == CrossVerdict::kAgrees;
  };
  for (size_t u = 0; u + 1 < prof.size(); ++u) {
    if (!confirmed(u) || !confirmed(u + 1)) continue;
    if (std::abs(prof[u].v - prof[u + 1].v) > params.continuity_px) continue;
    const auto a = PolarOf(probe, cam, u, prof[u]), b = PolarOf(probe, cam, u + 1, prof[u + 1]);
    if (!a || !b) continue;
    out->push_back(a->angle <= b->angle ? Segment{*a, *b} : Segment{*b, *a});
  }
}

// True if `p` lies more than `margin` behind one of `segments` (sorted by a.angle, the longest
// spanning `span` radians) along its ray.
bool Behind(const Polar& p, const std::vector<Segment>& segments, double span, double margin) {
  auto first = std::lower_bound(
      segments.begin(), segments.end(), p.angle - span, [](const Segment& s, double angle) {
        return s.a.angle < angle;
      });
  for (auto s = first; s != segments.end() && s->a.angle <= p.angle; ++s) {
    if (p.angle > s->b.angle) continue;
    const double d = s->b.angle - s->a.angle;
    const double t = d > 0 ? (p.angle - s->a.angle) / d : 0;
    if (p.range > (1 - t) * s->a.range + t * s->b.range + margin) return true;
  }
  return false;
}

}  // namespace

std::vector<std::vector<bool>> LaserShadowed(const Probe& probe,
                                             const std::vector<image_proc::StripeProfile>& profiles,
                                             const std::vector<std::vector<CrossVerdict>>& verdicts,
                                             const TwoCameraParams& params) {
  std::vector<std::vector<bool>> out(profiles.size());
  for (size_t c = 0; c < profiles.size(); ++c) out[c].assign(profiles[c].size(), false);
  if (params.shadow_margin_mm <= 0) return out;
  std::vector<Segment> segments;
  for (size_t c = 0; c < profiles.size(); ++c)
    AddSegments(probe, static_cast<int>(c), profiles[c], verdicts.at(c), params, &segments);
  std::sort(segments.begin(), segments.end(), [](const Segment& x, const Segment& y) {
    return x.a.angle < y.a.angle;
  });
  double span = 0;
  for (const Segment& s : segments) span = std::max(span, s.b.angle - s.a.angle);
  for (size_t c = 0; c < profiles.size(); ++c)
    for (size_t u = 0; u < profiles[c].size(); ++u) {
      const auto p = PolarOf(probe, static_cast<int>(c), u, profiles[c][u]);
      if (p) out[c][u] = Behind(*p, segments, span, params.shadow_margin_mm);
    }
  return out;
}

}  // namespace povscan::cloud
