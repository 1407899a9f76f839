#include "cloud/free_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "cloud/rejection.h"
#include "core/error.h"

namespace povscan::cloud {

FreeSpaceParams LoadFreeSpaceParams(const YamlNode& node) {
  FreeSpaceParams p;
  if (node.IsScalar()) {  // free_space: true | false
    p.enabled = node.AsBool();
    return p;
  }
  YamlMap m(node);
  m.Get("enabled", &p.enabled);
  m.Get("bracket_mm", &p.bracket_mm, {0, 100, false, true});
  m.Get("margin_mm", &p.margin_mm, {0, 1000, false, true});
  m.Get("continuity_mm", &p.continuity_mm, {0, 1000, false, true});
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

bool Finite(const Eigen::Vector3d& p) { return p.allFinite() && p.cwiseAbs().maxCoeff() < 1e9; }

// X_LP: the sheet's frame L in P, with the sheet as { y_L = 0 }: its origin P's origin projected
// onto the plane, y_L the plane's normal, z_L the laser's central ray z_P projected onto it.
RigidTransform SheetFrame(const Eigen::Hyperplane<double, 3>& plane_P) {
  const Eigen::Vector3d n = plane_P.normal().normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - n.z() * n;
  POVSCAN_THROW_UNLESS(z.norm() > 1e-6, "free-space check", "a laser plane normal to z_P");
  z.normalize();
  Eigen::Matrix3d R_PL;
  R_PL << n.cross(z), n, z;
  RigidTransform X_PL = RigidTransform::Identity();
  X_PL.linear() = R_PL;
  X_PL.translation() = plane_P.projection(Eigen::Vector3d::Zero());
  return X_PL.inverse();
}

// The stretch of each laser ray a frame's fan is indexed over (mm): kDepthMm either side of its
// stripe, deeper than any window of rows the probe reads, so that every point a camera could
// have seen there finds the frame. It keeps the index linear in the points.
constexpr double kDepthMm = 100.0;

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
    for (const auto& X : X_WP) X_LW_.push_back(X_LP * X.inverse());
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
  }

  const std::vector<Polar>& Stripe(uint32_t f) const { return stripes_[f]; }
  const RigidTransform& X_LW(uint32_t f) const { return X_LW_[f]; }

  // The frames whose fans pass within one cell (at least 1.55 reach, see IndexFan) of p_W.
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
  // across them: a point within `reach` of the fan is then within 0.71 h + reach <= cell of a
  // sample in each axis, so Near's 27 cells find it.
  void IndexFan(uint32_t f) {
    const std::vector<Polar>& s = stripes_[f];
    const RigidTransform X_WL = X_LW_[f].inverse();
    const double h = 0.5 * cell_;
    std::vector<CellKey> cells;
    double kept = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < s.size(); ++i) {
      if (i + 1 < s.size() && (s[i].angle - kept) * s[i].range < h) continue;
      kept = s[i].angle;
      const Eigen::Vector3d ray(std::sin(kept), 0, std::cos(kept));
      const double end = s[i].range + kDepthMm;
      for (double r = std::max(0.0, s[i].range - kDepthMm); r < end + h; r += h)
        cells.push_back(CellOf(X_WL * (std::min(r, end) * ray)));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    for (const CellKey& c : cells) fans_[c].push_back(f);
  }

  double cell_;
  std::vector<std::vector<Polar>> stripes_;  // per frame
  std::vector<RigidTransform> X_LW_;         // per frame: the world in its sheet's frame
  std::unordered_map<CellKey, std::vector<uint32_t>, CellHash> fans_;
  std::vector<uint32_t> stamp_;  // per frame: the last query that found it
  uint32_t query_{0};
  std::vector<uint32_t> near_;
};

// What a frame's stripe says of a point p near its sheet, along its laser ray.
enum class Verdict { kNone, kFront, kNotFront };

// kFront: p lies in front of a continuous stretch of the stripe by more than the margin; kNone:
// outside the stripe, or at a gap or a depth jump in it.
Verdict Judge(const std::vector<Polar>& stripe,
              const Eigen::Vector3d& p_L,
              const FreeSpaceParams& params) {
  const Polar p = PolarOf(p_L);
  const auto it = std::upper_bound(
      stripe.begin(), stripe.end(), p.angle, [](double a, const Polar& s) { return a < s.angle; });
  if (it == stripe.begin() || it == stripe.end()) return Verdict::kNone;
  const Polar& a = *(it - 1);
  const Polar& b = *it;
  const double across = 0.5 * (a.range + b.range) * (b.angle - a.angle);
  if (across > params.continuity_mm || std::abs(b.range - a.range) > params.continuity_mm)
    return Verdict::kNone;
  const double w = b.angle > a.angle ? (p.angle - a.angle) / (b.angle - a.angle) : 0.5;
  const double range = a.range + w * (b.range - a.range);
  return p.range < range - params.margin_mm ? Verdict::kFront : Verdict::kNotFront;
}

// A nearby frame's sheet that judged the point: its signed distance from the sheet (mm), the
// sheet's normal (both in the world) and whether the point lies in front of its stripe.
struct Sheet {
  double s;
  Eigen::Vector3d n_W;
  bool front;
};

// Two sheets bracket a point when they are parallel (within about 5.7 degrees), on either side
// of it, and at most bracket_mm apart.
constexpr double kParallelCos = 0.995;

// s of `b` along a's normal, or NaN when the sheets are not parallel.
double OffsetAlong(const Sheet& a, const Sheet& b) {
  const double c = a.n_W.dot(b.n_W);
  if (std::abs(c) < kParallelCos) return std::numeric_limits<double>::quiet_NaN();
  return c > 0 ? b.s : -b.s;
}

// Whether sheets a and b bracket the point, both find it in front, and no parallel sheet between
// them finds it otherwise.
bool Brackets(const std::vector<Sheet>& sheets, size_t a, size_t b, double bracket_mm) {
  const Sheet& A = sheets[a];
  const double sb = OffsetAlong(A, sheets[b]);
  if (!(A.front && sheets[b].front && A.s * sb < 0 && std::abs(A.s - sb) <= bracket_mm))
    return false;
  for (const Sheet& c : sheets) {
    const double sc = OffsetAlong(A, c);
    if (!c.front && std::min(A.s, sb) < sc && sc < std::max(A.s, sb)) return false;
  }
  return true;
}

// The sheets of the other frames within bracket_mm of q that judge it.
std::vector<Sheet> Judges(FrameIndex* index, const CloudPoint& q, const FreeSpaceParams& params) {
  std::vector<Sheet> sheets;
  for (uint32_t f : index->Near(q.p_W)) {
    if (f == q.frame) continue;
    const Eigen::Vector3d p_L = index->X_LW(f) * q.p_W;
    if (std::abs(p_L.y()) > params.bracket_mm) continue;
    const Verdict v = Judge(index->Stripe(f), p_L, params);
    if (v != Verdict::kNone)
      sheets.push_back({p_L.y(), index->X_LW(f).linear().row(1).transpose(), v == Verdict::kFront});
  }
  return sheets;
}

int VotesAgainst(FrameIndex* index, const CloudPoint& q, const FreeSpaceParams& params) {
  const std::vector<Sheet> sheets = Judges(index, q, params);
  int votes = 0;
  for (size_t a = 0; a < sheets.size(); ++a)
    for (size_t b = a + 1; b < sheets.size(); ++b)
      votes += Brackets(sheets, a, b, params.bracket_mm);
  return votes;
}

}  // namespace

std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params) {
  FrameIndex index(cloud, X_WP, laser_plane_P, params.bracket_mm);
  std::vector<int> votes(cloud.size(), 0);
  for (size_t i = 0; i < cloud.size(); ++i)
    if (Finite(cloud[i].p_W)) votes[i] = VotesAgainst(&index, cloud[i], params);
  return votes;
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
