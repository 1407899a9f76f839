#include "parts/random_mould.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "core/error.h"
#include "core/pose.h"
#include "parts/prism.h"

namespace povscan::parts {

using Eigen::Vector2d;
using Eigen::Vector3d;

const EnumNames<FeatureKind>& FeatureKindNames() {
  static const EnumNames<FeatureKind> names = {{"boss", FeatureKind::kBoss},
                                               {"rib", FeatureKind::kRib},
                                               {"wall", FeatureKind::kWall},
                                               {"pocket", FeatureKind::kPocket},
                                               {"dome", FeatureKind::kDome}};
  return names;
}

void RandomMouldParams::Check(
    const std::function<std::string(const std::string&)>& source_of) const {
  auto range = [&](const Eigen::Vector2d& r, double lo, double hi, const char* key) {
    POVSCAN_THROW_UNLESS(
        std::isfinite(r[0]) && std::isfinite(r[1]) && r[0] <= r[1] && r[0] >= lo && r[1] <= hi,
        source_of(key),
        "must be [min, max] with ",
        lo,
        " <= min <= max <= ",
        hi,
        "; got [",
        r[0],
        ", ",
        r[1],
        "]");
  };
  POVSCAN_THROW_UNLESS(
      count >= 1 && count <= 10000, source_of("count"), "must lie in [1, 10000]; got ", count);
  range(size_mm, 50, 1000, "size_mm");
  range(features, 0, 50, "features");
  range(height_mm, 1, 100, "height_mm");
  range(draft_deg, 0, 30, "draft_deg");
  range(fillet_mm, 0, 5, "fillet_mm");
  POVSCAN_THROW_UNLESS(std::isfinite(plate_mm) && plate_mm > 0 && plate_mm <= 100,
                       source_of("plate_mm"),
                       "must lie in (0, 100]; got ",
                       plate_mm);
  POVSCAN_THROW_UNLESS(std::isfinite(margin_mm) && margin_mm >= 0 && margin_mm <= size_mm[0] / 4,
                       source_of("margin_mm"),
                       "must lie in [0, size_mm min / 4 = ",
                       size_mm[0] / 4,
                       "]; got ",
                       margin_mm);
  POVSCAN_THROW_UNLESS(!kinds.empty(), source_of("kinds"), "lists no feature kind");
}

RandomMouldParams LoadRandomMouldParams(const YamlNode& node) {
  RandomMouldParams p;
  YamlMap m(node);
  m.Get("count", &p.count);
  int seed = static_cast<int>(p.seed);
  m.Get("seed", &seed, {0, 2147483647.0});
  p.seed = static_cast<uint64_t>(seed);
  m.Get("size_mm", &p.size_mm);
  m.Get("plate_mm", &p.plate_mm);
  m.Get("features", &p.features);
  m.Get("height_mm", &p.height_mm);
  m.Get("draft_deg", &p.draft_deg);
  m.Get("fillet_mm", &p.fillet_mm);
  m.Get("margin_mm", &p.margin_mm);
  if (auto k = m.Maybe("kinds")) {
    POVSCAN_THROW_UNLESS(k->IsSequence(), k->Source(), "must be a list of feature kinds");
    p.kinds.clear();
    for (const YamlNode& e : k->Elements()) {
      FeatureKind kind;
      const std::string name = e.AsString();
      POVSCAN_THROW_UNLESS(ParseName(FeatureKindNames(), name, &kind),
                           e.Source(),
                           "'",
                           name,
                           "' is not a feature kind (",
                           ListNames(FeatureKindNames()),
                           ")");
      p.kinds.push_back(kind);
    }
  }
  m.Finish();
  for (const double v : {p.features[0], p.features[1]})
    POVSCAN_THROW_UNLESS(v == std::floor(v),
                         node.Child("features").Source(),
                         "feature counts must be whole numbers; got ",
                         v);
  p.Check([&](const std::string& key) {
    const YamlNode c = node.Child(key);
    return c.Defined() ? c.Source() : node.Source();
  });
  return p;
}

namespace {

// Uniform draws from mt19937_64's standard sequence (std::uniform_*_distribution are not the
// same on every standard library).
class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed) {}
  double U() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  double In(double lo, double hi) { return lo + (hi - lo) * U(); }
  double In(const Vector2d& r) { return In(r[0], r[1]); }
  int Int(int lo, int hi) {
    return lo + static_cast<int>(std::min<double>(hi - lo, U() * (hi - lo + 1)));
  }
  bool Coin() { return U() < 0.5; }

 private:
  std::mt19937_64 rng_;
};

// A side profile that fits a footprint of inradius `inradius`: the top's inset (draft and round)
// at most 0.8 of it, both rounds within 0.9 of the height.
SideProfile FitProfile(SideProfile s, double inradius) {
  s.top_fillet_mm = std::min({s.top_fillet_mm, 0.4 * inradius, 0.45 * s.height_mm});
  s.foot_fillet_mm = std::min(s.foot_fillet_mm, 0.45 * s.height_mm);
  const double room = 0.8 * inradius - 1.05 * s.top_fillet_mm;
  const double max_tan = std::max(0.0, room / (s.height_mm - s.top_fillet_mm));
  s.draft_deg = std::min(s.draft_deg, RadToDeg(std::atan(max_tan)));
  return s;
}

std::string Fmt(double v) { return Str(std::round(v * 10) / 10); }

class Builder {
 public:
  Builder(const RandomMouldParams& p, uint64_t seed) : p_(p), d_(seed) {
    m_.seed = seed;
    sx_ = d_.In(p.size_mm);
    sy_ = d_.In(p.size_mm);
    m_.plate = {Vector3d(-sx_ / 2, -sy_ / 2, 0), Vector3d(sx_ / 2, sy_ / 2, p.plate_mm)};
    m_.region_min = Vector2d(-sx_ / 2 + p.margin_mm, -sy_ / 2 + p.margin_mm);
    m_.region_max = -m_.region_min;
  }

  RandomMould Build() {
    const int n = d_.Int(static_cast<int>(p_.features[0]), static_cast<int>(p_.features[1]));
    for (int i = 0; i < n; ++i) {
      const FeatureKind kind = p_.kinds[d_.Int(0, static_cast<int>(p_.kinds.size()) - 1)];
      switch (kind) {
        case FeatureKind::kBoss:
          AddBoss();
          break;
        case FeatureKind::kRib:
          AddBlade("rib", d_.In(1, 2.5), d_.In(12, 35), d_.In(p_.height_mm));
          break;
        case FeatureKind::kWall:
          AddBlade("wall",
                   d_.In(3, 6),
                   d_.In(25, 50),
                   d_.In(0.5 * (p_.height_mm[0] + p_.height_mm[1]), p_.height_mm[1]));
          break;
        case FeatureKind::kPocket:
          AddPocket();
          break;
        case FeatureKind::kDome:
          AddDome();
          break;
      }
    }
    return std::move(m_);
  }

 private:
  double Floor() const { return p_.plate_mm; }
  double Fit() const { return 0.45 * std::min(sx_, sy_); }  // largest footprint radius

  // A centre that keeps a footprint of radius `reach` on the plate, 1 mm inside its edges (the
  // features are sized to fit first: a feature off the plate is a bug, not a draw).
  Vector2d Place(double reach) {
    const double hx = sx_ / 2 - reach - 1, hy = sy_ / 2 - reach - 1;
    POVSCAN_THROW_UNLESS(hx >= 0 && hy >= 0,
                         "random mould",
                         "a feature reaching ",
                         reach,
                         " mm does not fit on the plate (",
                         sx_,
                         " x ",
                         sy_,
                         " mm)");
    return {d_.In(-hx, hx), d_.In(-hy, hy)};
  }

  SideProfile DrawProfile(double height) {
    SideProfile s;
    s.height_mm = height;
    s.draft_deg = d_.In(p_.draft_deg);
    s.top_fillet_mm = d_.In(p_.fillet_mm);
    s.foot_fillet_mm = d_.In(p_.fillet_mm);
    return s;
  }

  static std::string Describe(const SideProfile& s) {
    return Str("height ",
               Fmt(s.height_mm),
               ", draft ",
               Fmt(s.draft_deg),
               " deg, top round ",
               Fmt(s.top_fillet_mm),
               ", foot round ",
               Fmt(s.foot_fillet_mm),
               " mm");
  }

  static std::string At(const Vector2d& c) {
    return Str(" at (", Fmt(c.x()), ", ", Fmt(c.y()), ")");
  }

  // A block standing on the floor: `foot` (about the origin, reaching `reach` from it) swept up
  // `s` fitted to the footprint, placed on the plate; `what` begins its description.
  void AddBlock(Polygon foot, double reach, SideProfile s, const std::string& what) {
    s = FitProfile(s, Inradius(foot));
    // A foot round flares the outline out by up to its radius (sqrt 2 of it at a square corner).
    const Vector2d c = Place(reach + std::sqrt(2.0) * s.foot_fillet_mm);
    for (auto& v : foot) v += c;
    m_.meshes.push_back(Boss(foot, s, Floor()));
    m_.features.push_back(Str(what, At(c), ", ", Describe(s)));
  }

  void AddBoss() {
    const bool round = d_.Coin();
    const double angle = d_.In(0, M_PI);
    Vector2d half(d_.In(5, 20), d_.In(5, 20));
    const double room = Fit() - std::sqrt(2.0) * p_.fillet_mm[1];  // for the footprint itself
    const double radius = std::min(d_.In(5, 18), room);
    const SideProfile s = DrawProfile(d_.In(p_.height_mm));
    half *= std::min(1.0, room / half.norm());
    if (round)
      AddBlock(RegularPolygon({0, 0}, radius, 24),
               radius,
               s,
               Str("boss, round, radius ", Fmt(radius), " mm"));
    else
      AddBlock(Rectangle({0, 0}, half, angle),
               half.norm(),
               s,
               Str("boss, ",
                   Fmt(2 * half.x()),
                   " x ",
                   Fmt(2 * half.y()),
                   " mm turned ",
                   Fmt(RadToDeg(angle)),
                   " deg"));
  }

  // A rib or a wall: a long thin block at any angle in plan.
  void AddBlade(const char* what, double half_width, double half_length, double height) {
    const double angle = d_.In(0, M_PI);
    const SideProfile s = DrawProfile(height);
    const double room = Fit() - std::sqrt(2.0) * p_.fillet_mm[1];
    half_length = std::min(half_length, std::sqrt(room * room - half_width * half_width));
    const Vector2d half(half_length, half_width);
    AddBlock(Rectangle({0, 0}, half, angle),
             half.norm(),
             s,
             Str(what,
                 ", ",
                 Fmt(2 * half_length),
                 " x ",
                 Fmt(2 * half_width),
                 " mm turned ",
                 Fmt(RadToDeg(angle)),
                 " deg"));
  }

  void AddPocket() {
    const double angle = d_.In(0, M_PI);
    Vector2d half(d_.In(10, 25), d_.In(8, 20));
    const double wall = d_.In(4, 10), depth = d_.In(p_.height_mm);
    double inner = d_.In(p_.draft_deg), outer = d_.In(p_.draft_deg);
    // Keep at least 1.5 mm of wall at the top: scale both drafts' run down together.
    const double run = depth * (std::tan(DegToRad(inner)) + std::tan(DegToRad(outer)));
    if (run > wall - 1.5) {
      const double k = (wall - 1.5) / run;
      inner = RadToDeg(std::atan(k * std::tan(DegToRad(inner))));
      outer = RadToDeg(std::atan(k * std::tan(DegToRad(outer))));
    }
    // The frame's outer corner reaches |half| + sqrt 2 wall; shrink the pocket until it fits.
    const double room = Fit() - std::sqrt(2.0) * wall;
    half *= std::min(1.0, room / half.norm());
    const Vector2d c = Place((half + Vector2d(wall, wall)).norm());
    for (auto& side : PocketFrame(c, half, angle, wall, depth, inner, outer, Floor()))
      m_.meshes.push_back(std::move(side));
    m_.features.push_back(Str("pocket, ",
                              Fmt(2 * half.x()),
                              " x ",
                              Fmt(2 * half.y()),
                              " mm turned ",
                              Fmt(RadToDeg(angle)),
                              " deg",
                              At(c),
                              ", depth ",
                              Fmt(depth),
                              ", walls ",
                              Fmt(wall),
                              " mm, drafts ",
                              Fmt(inner),
                              " (inside) and ",
                              Fmt(outer),
                              " deg (outside)"));
  }

  void AddDome() {
    const double radius = std::min(d_.In(10, 30), Fit());
    const double cap = std::min(d_.In(p_.height_mm), 0.9 * radius);
    const double foot = std::sqrt(radius * radius - (radius - cap) * (radius - cap));
    const Vector2d c = Place(foot);
    m_.meshes.push_back(Dome(c, radius, cap, Floor()));
    m_.features.push_back(Str("dome, sphere radius ",
                              Fmt(radius),
                              " mm",
                              At(c),
                              ", ",
                              Fmt(cap),
                              " mm above the floor, ",
                              Fmt(2 * foot),
                              " mm across"));
  }

  const RandomMouldParams& p_;
  Draw d_;
  double sx_{0}, sy_{0};
  RandomMould m_;
};

}  // namespace

Workpiece RandomMould::ToWorkpiece() const {
  Workpiece w;
  w.parts.push_back(plate);
  for (const auto& m : meshes) w.parts.push_back(m);
  return w;
}

RandomMould MakeRandomMould(const RandomMouldParams& params, uint64_t seed) {
  params.Check([](const std::string& key) { return Str("random_moulds key '", key, "'"); });
  return Builder(params, seed).Build();
}

}  // namespace povscan::parts
