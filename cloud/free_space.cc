#include "cloud/free_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "cloud/rejection.h"
#include "core/error.h"

namespace povscan::cloud {
namespace {
// The loader's bounds (mm): a bracket beyond 10 mm spans twenty profiles of any useful spacing;
// the stripe is interpolated only across gaps the index samples (IndexFan: h >= 2 mm).
constexpr double kMaxBracketMm = 10;
constexpr double kMaxContinuityMm = 2;
}  // namespace

FreeSpaceParams LoadFreeSpaceParams(const YamlNode& node) {
  FreeSpaceParams p;
  if (node.IsScalar()) {  // free_space: true | false
    p.enabled = node.AsBool();
    return p;
  }
  YamlMap m(node);
  m.Get("enabled", &p.enabled);
  m.Get("bracket_mm", &p.bracket_mm, {0, kMaxBracketMm, false, true});
  m.Get("margin_mm", &p.margin_mm, {0, 1000, false, true});
  m.Get("continuity_mm", &p.continuity_mm, {0, kMaxContinuityMm, false, true});
  m.Get("min_votes", &p.min_votes, {1, 1e6});
  m.Finish();
  return p;
}

namespace {

// A stripe sample in its frame's laser plane, in polar coordinates about the laser origin: the
// angle from +z_P towards +x_P and the range.
struct Polar {
  double angle, range;
};

Polar PolarOf(const Eigen::Vector3d& p_L) {
  return {std::atan2(p_L.x(), p_L.z()), std::hypot(p_L.x(), p_L.z())};
}

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator<(const CellKey& o) const { return std::tie(x, y, z) < std::tie(o.x, o.y, o.z); }
};

struct CellHash {
  size_t operator()(const CellKey& k) const {
    return static_cast<size_t>(k.x * 73856093) ^ static_cast<size_t>(k.y * 19349663) ^
           static_cast<size_t>(k.z * 83492791);
  }
};

// Points further than this from the origin (mm) are left unjudged and judge nothing: no scanner
// measures there, and the cell arithmetic stays far from overflow.
constexpr double kFarMm = 1e9;

bool Finite(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() < kFarMm; }

// X_LP: the sheet's frame L in P, with the sheet as { y_L = 0 }: its origin P's origin projected
// onto the plane, y_L the plane's normal, z_L the laser's central ray z_P projected onto it.
RigidTransform SheetFrame(const Eigen::Hyperplane<double, 3>& plane_P) {
  const Eigen::Vector3d n = plane_P.normal().normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - n.z() * n;
  POVSCAN_THROW_UNLESS(z.norm() > 1e-6,
                       "free-space check: the probe's laser plane",
                       "normal (",
                       n.transpose(),
                       ") along z_P: the sheet contains no laser ray");
  z.normalize();
  Eigen::Matrix3d R_PL;
  R_PL << n.cross(z), n, z;
  RigidTransform X_PL = RigidTransform::Identity();
  X_PL.linear() = R_PL;
  X_PL.translation() = plane_P.projection(Eigen::Vector3d::Zero());
  return X_PL.inverse();
}

// The stretch of each laser ray a frame's fan is indexed over (mm): kDepthMm either side of its
// stripe, deeper than any window of rows the probe reads (a point further from a frame's stripe
// than this is not judged by it). It keeps the index linear in the points.
constexpr double kDepthMm = 100.0;
// A cell lists at most this many frames, thinned evenly beyond (frames closer than 4 / 64 mm:
// no pass flies so densely), and a point is judged by at most kMaxSheets sheets, the nearest:
// the work per point is bounded whatever the frames.
constexpr size_t kMaxFramesPerCell = 64;
constexpr size_t kMaxSheets = 64;

// Each frame's stripe sorted by laser angle, and the frames whose fans (each laser ray within
// kDepthMm of the stripe, on either side) pass through each cell.
class FrameIndex {
 public:
  FrameIndex(const PointCloud& cloud,
             const std::vector<RigidTransform>& X_WP,
             const Eigen::Hyperplane<double, 3>& plane_P,
             double reach)
      : cell_(std::max(4.0, 2 * reach)), stamp_(X_WP.size(), 0) {
    const RigidTransform X_LP = SheetFrame(plane_P);
    stripes_.resize(X_WP.size());
    X_LW_.reserve(X_WP.size());
    for (const auto& X : X_WP) {
      X_LW_.push_back(X_LP * X.inverse());
      origin_W_.push_back(X_LW_.back().inverse().translation());
    }
    for (const auto& q : cloud) {
      POVSCAN_THROW_UNLESS(q.frame < X_WP.size(),
                           "free-space check",
                           "a point of frame ",
                           q.frame,
                           " with poses for ",
                           X_WP.size(),
                           " frames");
      if (Finite(q.p_W)) stripes_[q.frame].push_back(PolarOf(X_LW_[q.frame] * q.p_W));
    }
    for (uint32_t f = 0; f < stripes_.size(); ++f) {
      std::sort(stripes_[f].begin(), stripes_[f].end(), [](const Polar& a, const Polar& b) {
        return std::tie(a.angle, a.range) < std::tie(b.angle, b.range);
      });
      IndexFan(f);
    }
    for (auto& [cell, frames] : fans_) Thin(&frames);
  }

  const std::vector<Polar>& Stripe(uint32_t f) const { return stripes_[f]; }
  const RigidTransform& X_LW(uint32_t f) const { return X_LW_[f]; }
  // The origin of frame f's laser rays (L's: P's origin projected onto the sheet) in the world.
  const Eigen::Vector3d& Origin(uint32_t f) const { return origin_W_[f]; }

  // The frames whose fans pass within `reach` of p_W (IndexFan), each once.
  const std::vector<uint32_t>& Near(const Eigen::Vector3d& p_W) {
    ++query_;
    near_.clear();
    const CellKey c = CellOf(p_W);
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = fans_.find({c.x + dx, c.y + dy, c.z + dz});
          if (it == fans_.end()) continue;
          for (uint32_t f : it->second)
            if (stamp_[f] != query_) {
              stamp_[f] = query_;
              near_.push_back(f);
            }
        }
    return near_;
  }

 private:
  CellKey CellOf(const Eigen::Vector3d& p) const {
    return {static_cast<int64_t>(std::floor(p.x() / cell_)),
            static_cast<int64_t>(std::floor(p.y() / cell_)),
            static_cast<int64_t>(std::floor(p.z() / cell_))};
  }

  // Frame f into the cells its fan passes through, sampled h = cell / 2 apart along its rays and
  // across them (at the far end of the stretch; a ray is kept also where the range jumps): a
  // point within `reach` of the fan is then within 0.71 h + reach <= cell of a sample in each
  // axis (cell >= 1.55 reach), so Near's 27 cells find it. Judge interpolates only across gaps
  // of continuity_mm <= h.
  void IndexFan(uint32_t f) {
    const std::vector<Polar>& s = stripes_[f];
    const RigidTransform X_WL = X_LW_[f].inverse();
    const double h = 0.5 * cell_;
    std::vector<CellKey> cells;
    double kept = -std::numeric_limits<double>::infinity(), kept_range = 0;
    for (size_t i = 0; i < s.size(); ++i) {
      if (i + 1 < s.size() && (s[i].angle - kept) * (s[i].range + kDepthMm) < h &&
          std::abs(s[i].range - kept_range) < 0.5 * kDepthMm)
        continue;
      kept = s[i].angle;
      kept_range = s[i].range;
      const Eigen::Vector3d ray(std::sin(kept), 0, std::cos(kept));
      const double end = s[i].range + kDepthMm;
      for (double r = std::max(0.0, s[i].range - kDepthMm); r < end + h; r += h)
        cells.push_back(CellOf(X_WL * (std::min(r, end) * ray)));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    for (const CellKey& c : cells) fans_[c].push_back(f);
  }

  // At most kMaxFramesPerCell of `frames`, evenly spread over them.
  static void Thin(std::vector<uint32_t>* frames) {
    const size_t n = frames->size();
    if (n <= kMaxFramesPerCell) return;
    std::vector<uint32_t> kept;
    for (size_t k = 0; k < kMaxFramesPerCell; ++k)
      kept.push_back((*frames)[k * n / kMaxFramesPerCell]);
    frames->swap(kept);
  }

  double cell_;
  std::vector<std::vector<Polar>> stripes_;  // per frame
  std::vector<RigidTransform> X_LW_;         // per frame: the world in its sheet's frame
  std::vector<Eigen::Vector3d> origin_W_;    // per frame: its laser origin in the world
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> fans_;
  std::vector<uint64_t> stamp_;  // per frame: the last query that found it
  uint64_t query_{0};
  std::vector<uint32_t> near_;
};

// What a frame's stripe says of a point p near its sheet, along its laser ray.
enum class Verdict { kNone, kFront, kNotFront };

// A verdict and how far p lies behind the stripe along the ray (mm; negative in front): behind
// the interpolated stripe, or where the samples near the ray jump, behind the farthest of them
// (in front of the nearest, for kFront).
struct Seen {
  Verdict verdict{Verdict::kNone};
  double behind{0};
  // kNone at a step's gap (no wider than bracket_mm, its ends more than continuity_mm apart in
  // range): behind is that of both its ends.
  bool gap{false};
};

// The stripe's samples near a point's ray that judge it: at most this many either side of the
// two about its angle, the nearest in angle, so that the work per judgement stays bounded.
constexpr size_t kMaxWindowSide = 32;

// The stripe's samples within `half_angle` of a point's laser angle (at most kMaxWindowSide
// beyond each of the two about it, a and b): their span of ranges, and how far in range the
// farthest of them lies from their least-squares line (in the across distance at `range`, mm;
// with `fit` only): small on a continuous surface of any slope, large at a depth jump or on a face
// the sheet grazes, whose samples' order in angle the noise decides.
struct Window {
  double near{0}, far{0}, residual{0};
};

Window NearRay(const std::vector<Polar>& stripe,
               std::vector<Polar>::const_iterator a,
               std::vector<Polar>::const_iterator b,
               const Polar& p,
               double half_angle,
               bool fit) {
  auto first = a, last = b;
  for (size_t n = 0;
       n < kMaxWindowSide && first != stripe.begin() && (first - 1)->angle >= p.angle - half_angle;
       ++n)
    --first;
  for (size_t n = 0;
       n < kMaxWindowSide && last + 1 != stripe.end() && (last + 1)->angle <= p.angle + half_angle;
       ++n)
    ++last;
  Window w{first->range, first->range, 0};
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (auto it = first; it <= last; ++it) {
    w.near = std::min(w.near, it->range);
    w.far = std::max(w.far, it->range);
    const double x = (it->angle - p.angle) * p.range;
    n += 1, sx += x, sy += it->range, sxx += x * x, sxy += x * it->range;
  }
  if (!fit) return w;
  const double vxx = sxx - sx * sx / n;
  const double slope = vxx > 1e-12 ? (sxy - sx * sy / n) / vxx : 0.0;
  for (auto it = first; it <= last; ++it) {
    const double x = (it->angle - p.angle) * p.range;
    w.residual = std::max(w.residual, std::abs(it->range - (sy / n + slope * (x - sx / n))));
  }
  return w;
}

// kFront: p lies more than the margin in front of the stripe, interpolated between the two
// samples about its angle where the samples near its ray are continuous, or else (a depth jump,
// a face the sheet grazes) in front of every one of them; kNone: outside the stripe, at a gap in
// it (Seen::gap at a step's), or within a jump's span of ranges.
Seen Judge(const std::vector<Polar>& stripe,
           const Eigen::Vector3d& p_L,
           const FreeSpaceParams& params) {
  const Polar p = PolarOf(p_L);
  const auto it = std::upper_bound(
      stripe.begin(), stripe.end(), p.angle, [](double a, const Polar& s) { return a < s.angle; });
  if (it == stripe.begin() || it == stripe.end()) return {};
  const Polar& a = *(it - 1);
  const Polar& b = *it;
  const double across = 0.5 * (a.range + b.range) * (b.angle - a.angle);
  if (across > params.continuity_mm) {
    // A step whose face the stripe does not hold: the ray met one of its two surfaces or the face
    // between them first. Ends at one range may hide a pit, a hole: nothing is known.
    if (across > params.bracket_mm || std::abs(b.range - a.range) <= params.continuity_mm)
      return {};
    return {Verdict::kNone, p.range - std::max(a.range, b.range), true};
  }
  // The samples within continuity_mm across of p's ray. Unless they lie on a line within
  // continuity_mm, with a and b this close in range, the first surface along the ray is known
  // only to lie within their span.
  const bool jump = std::abs(b.range - a.range) > params.continuity_mm;
  const Window win = NearRay(
      stripe, it - 1, it, p, params.continuity_mm / std::max(p.range, params.continuity_mm), !jump);
  if (jump || win.residual > params.continuity_mm) {
    if (p.range < win.near - params.margin_mm) return {Verdict::kFront, p.range - win.near};
    if (p.range >= win.far - params.margin_mm) return {Verdict::kNotFront, p.range - win.far};
    return {};
  }
  const double w = (p.angle - a.angle) / (b.angle - a.angle);  // b.angle > a.angle
  const double behind = p.range - (a.range + w * (b.range - a.range));
  return {behind < -params.margin_mm ? Verdict::kFront : Verdict::kNotFront, behind};
}

// A nearby frame's sheet that judged the point: its signed distance from the sheet (mm), the
// sheet's normal (both in the world), whether the point lies in front of its stripe, how far it
// lies behind it (Seen::behind), the cosine and sine of the angle between the sheet's laser ray
// through the point and the point's own, and whether it judged at a gap (Seen::gap).
struct Sheet {
  double s;
  Eigen::Vector3d n_W;
  bool front;
  double behind;
  double ray_cos, ray_sin;
  bool gap;
};

// A sheet this close to a point (mm) passes through it: it lies on neither side.
constexpr double kThroughMm = 1e-6;

// Two sheets bracket a point when they are parallel (within about 5.7 degrees), on either side
// of it, and at most bracket_mm apart.
constexpr double kParallelCos = 0.995;

// The sheets parallel to `ref` (removed from `sheets`), each with its offset along ref's normal.
std::vector<Sheet> ParallelTo(const Sheet& ref, std::vector<Sheet>* sheets) {
  std::vector<Sheet> group, rest;
  for (const Sheet& c : *sheets) {
    const double cos = ref.n_W.dot(c.n_W);
    if (std::abs(cos) >= kParallelCos) {
      group.push_back(c);
      group.back().s = cos > 0 ? c.s : -c.s;
      group.back().n_W = ref.n_W;
    } else {
      rest.push_back(c);
    }
  }
  sheets->swap(rest);
  return group;
}

// The offsets of the sheets on one side of the point that find it in front, nearest first, up to
// the first that does not (it vetoes every pair beyond): `side` +1 or -1; a sheet through the
// point that does not find it in front vetoes both sides.
std::vector<double> FrontRun(std::vector<Sheet> group, int side) {
  std::erase_if(group, [&](const Sheet& c) { return side * c.s < 0 || c.gap; });
  // Nearest first; at one offset, a sheet that disagrees before one that agrees.
  std::sort(group.begin(), group.end(), [&](const Sheet& a, const Sheet& b) {
    return std::make_tuple(side * a.s, a.front) < std::make_tuple(side * b.s, b.front);
  });
  std::vector<double> run;
  for (const Sheet& c : group) {
    if (!c.front) break;
    if (c.s != 0) run.push_back(std::abs(c.s));
  }
  return run;
}

// The bracketing pairs of one parallel group: a sheet of each side's front run, at most
// bracket_mm apart.
int BracketingPairs(const std::vector<Sheet>& group, double bracket_mm) {
  const std::vector<double> below = FrontRun(group, -1), above = FrontRun(group, +1);
  int pairs = 0;
  size_t j = above.size();
  for (double d : below) {  // nearest first: the above sheets within reach only shrink
    while (j > 0 && d + above[j - 1] > bracket_mm) --j;
    pairs += static_cast<int>(j);
  }
  return pairs;
}

// The sheets of the other frames within bracket_mm of q that judge it: the kMaxSheets nearest.
std::vector<Sheet> Judges(FrameIndex* index, const CloudPoint& q, const FreeSpaceParams& params) {
  std::vector<Sheet> sheets;
  const Eigen::Vector3d own_W = (q.p_W - index->Origin(q.frame)).normalized();
  for (uint32_t f : index->Near(q.p_W)) {
    if (f == q.frame) continue;
    const Eigen::Vector3d p_L = index->X_LW(f) * q.p_W;
    if (std::abs(p_L.y()) > params.bracket_mm) continue;
    const Seen seen = Judge(index->Stripe(f), p_L, params);
    if (seen.verdict == Verdict::kNone && !seen.gap) continue;
    const Eigen::Vector3d ray_W =
        index->X_LW(f).linear().transpose() * Eigen::Vector3d(p_L.x(), 0, p_L.z()).normalized();
    sheets.push_back({p_L.y(),
                      index->X_LW(f).linear().row(1).transpose(),
                      seen.verdict == Verdict::kFront,
                      seen.behind,
                      ray_W.dot(own_W),
                      ray_W.cross(own_W).norm(),
                      seen.gap});
  }
  if (sheets.size() > kMaxSheets) {
    std::nth_element(sheets.begin(),
                     sheets.begin() + kMaxSheets,
                     sheets.end(),
                     [](const Sheet& a, const Sheet& b) { return std::abs(a.s) < std::abs(b.s); });
    sheets.resize(kMaxSheets);
  }
  return sheets;
}

// What the sheets on one side of a point say of the surface there: the nearest one's offset
// (mm) and how far the point lies behind that surface (NaN: not known).
struct Side {
  double s1{std::numeric_limits<double>::quiet_NaN()};
  double behind{std::numeric_limits<double>::quiet_NaN()};
};

// True if sheet c may say where the surface lies along the point's own ray: it finds the point
// on or in front of its stripe (within margin_mm behind: it may clear the point, from any
// direction), or its ray runs along the point's own, the same way, so that the point's ray,
// followed back to the depth it lies behind, stays within half the sheet's offset of the sheet's
// ray (it passes between the sides' surface points; a ray the other way round never does).
bool AlongOwnRay(const Sheet& c, const FreeSpaceParams& params) {
  return c.behind <= params.margin_mm || c.behind * c.ray_sin <= 0.5 * std::abs(c.s) * c.ray_cos;
}

// The sheets on one side of the point (`side` +1 or -1) that may judge it (AlongOwnRay): how far
// it lies behind the surface they see, measured along its own ray (by |cos|, so that a sheet
// the other way round keeps its sign), the lesser of the nearest sheet's depth and the next
// one's at least half as far again, where the two agree within margin_mm (a level surface
// across the sheets, as a floor, a top or a face across them); else NaN. A side that slopes
// either way by more than that, as either side of a concave crease, never judges it.
Side SideBehind(const std::vector<Sheet>& group, int side, const FreeSpaceParams& params) {
  std::vector<const Sheet*> on;
  for (const Sheet& c : group)
    if (side * c.s > kThroughMm && AlongOwnRay(c, params)) on.push_back(&c);
  std::sort(on.begin(), on.end(), [](const Sheet* a, const Sheet* b) {
    return std::abs(a->s) < std::abs(b->s);
  });
  if (on.empty()) return {};
  const Sheet& n1 = *on.front();
  const double s1 = std::abs(n1.s);
  const auto n2 = std::find_if(
      on.begin() + 1, on.end(), [&](const Sheet* c) { return std::abs(c->s) >= 1.5 * s1; });
  if (n2 == on.end()) return {};
  const double b1 = n1.behind * std::abs(n1.ray_cos);
  const double b2 = (*n2)->behind * std::abs((*n2)->ray_cos);
  if (!(std::abs(b2 - b1) <= params.margin_mm)) return {};
  return {s1, std::min(b1, b2)};
}

// True if the point lies more than margin_mm behind a level surface on both sides of it
// (SideBehind, the nearest sheets at most bracket_mm apart) and no sheet through it finds it
// otherwise: its own laser ray would have had to cross that surface to reach it. The occlusion
// half of the visibility constraint (Merrell et al. 2007, s. 4.2), judged by the sheets of one
// direction (`group`), whichever way the point's own sheet lies.
bool Occluded(const std::vector<Sheet>& group, const FreeSpaceParams& params) {
  for (const Sheet& c : group)
    if (std::abs(c.s) <= kThroughMm && !(c.behind > params.margin_mm)) return false;
  const Side a = SideBehind(group, -1, params), b = SideBehind(group, +1, params);
  return a.s1 + b.s1 <= params.bracket_mm && a.behind > params.margin_mm &&
         b.behind > params.margin_mm;
}

// The votes against q over its sheets grouped by direction: the bracketing pairs that find it in
// front, and one where the group finds it occluded.
int VotesAgainst(FrameIndex* index, const CloudPoint& q, const FreeSpaceParams& params) {
  std::vector<Sheet> sheets = Judges(index, q, params);
  int votes = 0;
  while (!sheets.empty()) {
    const std::vector<Sheet> group = ParallelTo(sheets.front(), &sheets);
    votes += BracketingPairs(group, params.bracket_mm) + (Occluded(group, params) ? 1 : 0);
  }
  return votes;
}

}  // namespace

std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params) {
  return FreeSpaceVotes(cloud, X_WP, laser_plane_P, params, 0, cloud.size());
}

std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params,
                                size_t first,
                                size_t count) {
  POVSCAN_THROW_UNLESS(first <= cloud.size() && count <= cloud.size() - first,
                       "free-space check",
                       "points [",
                       first,
                       ", +",
                       count,
                       ") of a cloud of ",
                       cloud.size());
  FrameIndex index(cloud, X_WP, laser_plane_P, params.bracket_mm);
  std::vector<int> votes(count, 0);
  for (size_t i = 0; i < count; ++i)
    if (Finite(cloud[first + i].p_W)) votes[i] = VotesAgainst(&index, cloud[first + i], params);
  return votes;
}

namespace {

// Frame j's sheet in the world: X_WP applied to the plane n . p + d = 0 (n' = R n,
// d' = d - n' . t).
Eigen::Hyperplane<double, 3> SheetOf(const RigidTransform& X_WP,
                                     const Eigen::Hyperplane<double, 3>& plane_P) {
  const Eigen::Vector3d n_W = X_WP.linear() * plane_P.normal();
  return Eigen::Hyperplane<double, 3>(n_W, plane_P.offset() - n_W.dot(X_WP.translation()));
}

// Sheets this parallel (either way round, to rounding) share one offset axis: a raster pass.
constexpr double kSameDirection = 1 - 1e-12;

}  // namespace

StreamFrames::StreamFrames(const std::vector<RigidTransform>& X_WP,
                           const std::vector<int>& pass,
                           const std::vector<bool>& usable,
                           const Eigen::Hyperplane<double, 3>& laser_plane_P,
                           const FreeSpaceParams& params,
                           size_t points_per_frame)
    : params_(params), usable_(usable) {
  const size_t n = X_WP.size();
  POVSCAN_THROW_UNLESS(pass.size() == n && usable.size() == n,
                       "free-space check",
                       n,
                       " poses, ",
                       pass.size(),
                       " passes and ",
                       usable.size(),
                       " usable flags");
  for (const auto& X : X_WP) sheet_.push_back(SheetOf(X, laser_plane_P));
  run_start_.resize(n);
  run_end_.resize(n);
  for (size_t k = 0; k < n; ++k)
    run_start_[k] = k > 0 && pass[k - 1] == pass[k] ? run_start_[k - 1] : static_cast<uint32_t>(k);
  for (size_t k = n; k-- > 0;)
    run_end_[k] =
        k + 1 < n && pass[k + 1] == pass[k] ? run_end_[k + 1] : static_cast<uint32_t>(k + 1);
  by_offset_.resize(n);
  earliest_.resize(n);
  for (size_t r = 0; r < n; r = run_end_[r]) {
    const Eigen::Vector3d& n0 = sheet_[r].normal();
    const double bytes = static_cast<double>(run_end_[r] - r) *
                         static_cast<double>(points_per_frame) * sizeof(CloudPoint);
    bool parallel = bytes <= kStreamPassBytes;
    std::vector<std::pair<double, uint32_t>> offsets;
    for (uint32_t j = r; j < run_end_[r] && parallel; ++j) {
      const double c = n0.dot(sheet_[j].normal());
      parallel = std::abs(c) >= kSameDirection;
      offsets.push_back({-sheet_[j].offset() * (c > 0 ? 1 : -1), j});  // n0 . p at the sheet
    }
    if (parallel) {
      std::sort(offsets.begin(), offsets.end());
      by_offset_[r] = std::move(offsets);
    }
  }
  for (size_t k = 0; k < n; ++k) {
    const uint32_t own = run_start_[k];
    const bool before = own > 0 && !by_offset_[run_start_[own - 1]].empty();
    const int64_t back = static_cast<int64_t>(k) - kStreamFrames;
    earliest_[k] =
        before ? run_start_[own - 1] : static_cast<uint32_t>(std::max<int64_t>(own, back));
  }
  for (size_t k = n; k-- > 1;) earliest_[k - 1] = std::min(earliest_[k - 1], earliest_[k]);
}

bool StreamFrames::Near(const Eigen::Hyperplane<double, 3>& sheet, const PointCloud& points) const {
  return std::any_of(points.begin(), points.end(), [&](const CloudPoint& q) {
    return Finite(q.p_W) && std::abs(sheet.signedDistance(q.p_W)) <= params_.bracket_mm;
  });
}

// The kStreamFrames frames of the pass before k's nearest its points whose sheets reach them:
// those whose offsets lie within the bracket of the points' range, nearest the middle first.
void StreamFrames::BeforeOf(const PointCloud& points_k,
                            uint32_t k,
                            std::vector<uint32_t>* out) const {
  const uint32_t own = run_start_[k];
  if (own == 0) return;
  const auto& offsets = by_offset_[run_start_[own - 1]];
  if (offsets.empty()) return;
  const Eigen::Vector3d& n0 = sheet_[run_start_[own - 1]].normal();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& q : points_k)
    if (Finite(q.p_W)) lo = std::min(lo, n0.dot(q.p_W)), hi = std::max(hi, n0.dot(q.p_W));
  if (lo > hi) return;
  const double mid = 0.5 * (lo + hi);
  auto right = std::lower_bound(offsets.begin(), offsets.end(), std::make_pair(mid, 0u));
  auto left = right;
  const double reach = 0.5 * (hi - lo) + params_.bracket_mm;
  for (int found = 0; found < kStreamFrames;) {
    const bool l = left != offsets.begin() && mid - std::prev(left)->first <= reach;
    const bool r = right != offsets.end() && right->first - mid <= reach;
    if (!l && !r) break;
    const bool take_left = l && (!r || mid - std::prev(left)->first <= right->first - mid);
    const uint32_t j = take_left ? (--left)->second : (right++)->second;
    if (usable_[j] && Near(sheet_[j], points_k)) out->push_back(j), ++found;
  }
}

StreamJudges StreamFrames::JudgesOf(const PointCloud& points_k, uint32_t k) const {
  POVSCAN_THROW_UNLESS(
      k < sheet_.size(), "free-space check", "frame ", k, " of ", sheet_.size(), " frames");
  StreamJudges judges{{}, k};
  const uint32_t first = static_cast<uint32_t>(
      std::max<int64_t>(run_start_[k], static_cast<int64_t>(k) - kStreamFrames));
  const uint32_t end = std::min<uint32_t>(run_end_[k], k + kStreamFrames + 1);
  for (uint32_t j = first; j < end; ++j)
    if (j != k && usable_[j] && Near(sheet_[j], points_k)) judges.frames.push_back(j);
  if (!judges.frames.empty()) judges.last = std::max(k, judges.frames.back());
  BeforeOf(points_k, k, &judges.frames);
  std::sort(judges.frames.begin(), judges.frames.end());
  return judges;
}

double FreeSpaceStats::Precision() const {
  return judged && rejected ? static_cast<double>(right) / rejected
                            : std::numeric_limits<double>::quiet_NaN();
}

double FreeSpaceStats::Recall() const {
  return judged && outliers ? static_cast<double>(right) / outliers
                            : std::numeric_limits<double>::quiet_NaN();
}

FreeSpaceStats RejectInFreeSpace(const std::vector<RigidTransform>& X_WP,
                                 const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                 const FreeSpaceParams& params,
                                 const std::vector<double>& errors,
                                 double threshold,
                                 PointCloud* cloud,
                                 PointCloud* rejected) {
  FreeSpaceStats st;
  if (!params.enabled || cloud->empty()) return st;
  POVSCAN_THROW_UNLESS(errors.empty() || errors.size() == cloud->size(),
                       "free-space check",
                       errors.size(),
                       " errors for ",
                       cloud->size(),
                       " points");
  const std::vector<int> votes = FreeSpaceVotes(*cloud, X_WP, laser_plane_P, params);
  st.ran = true;
  st.checked = cloud->size();
  st.judged = !errors.empty();
  PointCloud kept;
  kept.reserve(cloud->size());
  for (size_t i = 0; i < cloud->size(); ++i) {
    const bool outlier = st.judged && IsOutlier(errors[i], threshold);
    st.outliers += outlier;
    if (votes[i] < params.min_votes) {
      kept.push_back((*cloud)[i]);
      continue;
    }
    ++st.rejected;
    st.right += outlier;
    if (rejected) rejected->push_back((*cloud)[i]);
  }
  cloud->swap(kept);
  return st;
}

}  // namespace povscan::cloud
