#include "planner/coverage.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <tuple>
#include <unordered_map>

#include "cloud/view_error.h"
#include "core/error.h"
#include "plot/map_plot.h"

namespace povscan::planner {

using Eigen::Vector2d;
using Eigen::Vector3d;

CoverageParams LoadCoverageParams(const YamlNode& node) {
  CoverageParams p;
  YamlMap m(node);
  m.Get("sample_step_mm", &p.sample_step_mm, Positive());
  // Larger, and every point is compared with most samples (and coverage means little).
  m.Get("tolerance_mm", &p.tolerance_mm, {0, 10, false, true});
  m.Get("max_tilt_deg", &p.max_tilt_deg, Between(0, 80));
  m.Get("tilt_step_deg", &p.tilt_step_deg, Positive());
  m.Get("max_incidence_deg", &p.max_incidence_deg, Between(0, 90));
  m.Finish();
  return p;
}

namespace {

// Integer cell of a point for a hashed grid.
struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct CellHash {
  size_t operator()(const CellKey& k) const {
    return static_cast<size_t>(k.x * 73856093) ^ static_cast<size_t>(k.y * 19349663) ^
           static_cast<size_t>(k.z * 83492791);
  }
};
// Saturated: a cell far too small for the coordinates (or a non-finite point) still gives a key.
int64_t CellIndex(double v, double cell) {
  const double i = std::floor(v / cell);
  constexpr double kMax = 4e18;  // within int64_t
  return i != i ? 0 : static_cast<int64_t>(std::clamp(i, -kMax, kMax));
}
CellKey KeyOf(const Vector3d& p, double cell) {
  return {CellIndex(p.x(), cell), CellIndex(p.y(), cell), CellIndex(p.z(), cell)};
}

bool Scannable(const RayCaster& truth,
               const Probe& probe,
               const SurfaceSample& s,
               double standoff,
               const CoverageParams& prm) {
  const double cos_max = std::cos(prm.max_incidence_deg * M_PI / 180);
  const int steps = static_cast<int>(std::floor(prm.max_tilt_deg / prm.tilt_step_deg + 1e-9));
  for (int dir = 0; dir < 2; ++dir) {
    // Pass along y: the laser plane is x-z, the line along x. Pass along x: plane y-z.
    const Vector3d motion = dir == 0 ? Vector3d::UnitY() : Vector3d::UnitX();
    const Vector3d across = motion.cross(Vector3d(0, 0, -1));  // x_P
    for (int k = -steps; k <= steps; ++k) {
      const double tau = k * prm.tilt_step_deg * M_PI / 180;
      // z_P turns from straight down towards x_P by tau; O sits back along -z_P.
      const Vector3d z_P = std::cos(tau) * Vector3d(0, 0, -1) + std::sin(tau) * across;
      const Vector3d O = s.p - standoff * z_P;
      if (-z_P.dot(s.n) < cos_max) continue;  // too grazing (or the back face)
      if (!truth.SegmentClear(O, s.p, 1e-3)) continue;
      Eigen::Matrix3d R;  // the probe's orientation: x_P across, y_P along the motion, z_P
      R.col(0) = motion.cross(z_P);
      R.col(1) = motion;
      R.col(2) = z_P;
      for (const auto& c : probe.cameras) {
        const Vector3d C = O + R * c.X_PC.translation();
        if ((C - s.p).dot(s.n) <= 0) continue;
        if (truth.SegmentClear(C, s.p, 1e-3)) return true;
      }
    }
  }
  return false;
}

// Samples per axis over [lo, hi): centres lo + (i + 1/2) step below hi.
Eigen::Array2d SampleCounts(const Vector2d& lo, const Vector2d& hi, double step) {
  return ((hi - lo).array() / step - 0.5).ceil().max(0.0);
}

}  // namespace

namespace {
struct CoverageInputs {
  Vector2d lo, hi;
  CoverageParams params;
  int cameras{2};
};
}  // namespace

void CheckCoverageSize(const Vector2d& lo,
                       const Vector2d& hi,
                       const CoverageParams& prm,
                       int cameras,
                       const WorkBudget& budget) {
  static const CoverageParams d;
  static const std::vector<SizeDriver<CoverageInputs>> kDrivers = {
      {"coverage.sample_step_mm",
       [](CoverageInputs* in) { in->params.sample_step_mm = d.sample_step_mm; }},
      {"coverage.tilt_step_deg",
       [](CoverageInputs* in) { in->params.tilt_step_deg = d.tilt_step_deg; }},
      {"coverage.max_tilt_deg",
       [](CoverageInputs* in) { in->params.max_tilt_deg = d.max_tilt_deg; }},
      {"scan.region",
       [](CoverageInputs* in) {
         in->lo = Vector2d(-50, -50);
         in->hi = Vector2d(50, 50);
       }},
  };
  const CoverageSize size = PredictCoverageSize(lo, hi, prm, cameras);
  for (auto [kind, value] : {std::pair{WorkKind::kGridCells, size.samples},
                             std::pair{WorkKind::kRayCasts, size.ray_casts}}) {
    if (WithinLimit(budget.limits, kind, value)) continue;
    const bool cells = kind == WorkKind::kGridCells;
    const std::string key = DrivingKey(
        CoverageInputs{lo, hi, prm, cameras},
        kDrivers,
        [&](const CoverageInputs& x) {
          const CoverageSize z = PredictCoverageSize(x.lo, x.hi, x.params, x.cameras);
          return cells ? z.samples : z.ray_casts;
        },
        budget.limits.Of(kind),
        "scan.region");  // the samples and their rays grow with it
    CheckWork(budget, kind, value, key);
  }
}

CoverageSize PredictCoverageSize(const Vector2d& lo,
                                 const Vector2d& hi,
                                 const CoverageParams& prm,
                                 int cameras) {
  CoverageSize s;
  const Eigen::Array2d n = SampleCounts(lo, hi, prm.sample_step_mm);
  s.samples = n.x() * n.y();
  // Per sample: the ray down, then per pass direction and tilt the laser's segment and a segment
  // to each camera.
  const double tilts = 2 * std::floor(prm.max_tilt_deg / prm.tilt_step_deg + 1e-9) + 1;
  s.ray_casts = s.samples * (1 + 2 * tilts * (1 + cameras));
  return s;
}

std::vector<SurfaceSample> SampleScannableSurface(const RayCaster& truth,
                                                  const Probe& probe,
                                                  const Vector2d& lo,
                                                  const Vector2d& hi,
                                                  double standoff,
                                                  const CoverageParams& prm,
                                                  const WorkBudget& budget) {
  CheckCoverageSize(lo, hi, prm, static_cast<int>(probe.cameras.size()), budget);
  std::vector<SurfaceSample> out;
  const double step = prm.sample_step_mm;
  // Sample centres of a regular grid (by index: a step too small to change a large coordinate
  // cannot stall the loop); rays start well above any part.
  const Eigen::Array2d n = SampleCounts(lo, hi, step);
  for (double i = 0; i < n.x(); ++i)
    for (double j = 0; j < n.y(); ++j) {
      const double x = lo.x() + (i + 0.5) * step, y = lo.y() + (j + 0.5) * step;
      const auto hit = truth.Cast(Vector3d(x, y, 1e5), Vector3d(0, 0, -1));
      if (!hit) continue;
      SurfaceSample s;
      s.p = hit->p_W;
      s.n = hit->n_W;
      s.scannable = Scannable(truth, probe, s, standoff, prm);
      out.push_back(s);
    }
  return out;
}

// The samples by cell of the tolerance's size: a point covers samples in its cell and the 26
// around it.
struct CoverageAccumulator::Index {
  std::unordered_map<CellKey, std::vector<size_t>, CellHash> cells;
};

CoverageAccumulator::CoverageAccumulator(std::vector<SurfaceSample> samples, double tol)
    : samples_(std::move(samples)), tolerance_mm_(tol) {
  POVSCAN_THROW_UNLESS(tol > 0, "coverage tolerance", "must be positive, got ", tol);
  auto index = std::make_shared<Index>();
  for (size_t i = 0; i < samples_.size(); ++i) {
    samples_[i].covered = false;
    index->cells[KeyOf(samples_[i].p, tol)].push_back(i);
  }
  index_ = std::move(index);
}

void CoverageAccumulator::Add(const cloud::PointCloud& points) {
  for (const auto& q : points) {
    const CellKey k = KeyOf(q.p_W, tolerance_mm_);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = index_->cells.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == index_->cells.end()) continue;
          for (size_t i : it->second)
            if (!samples_[i].covered && (q.p_W - samples_[i].p).norm() <= tolerance_mm_)
              samples_[i].covered = true;
        }
  }
}

CoverageResult CoverageAccumulator::Result() const {
  CoverageResult r;
  for (const auto& s : samples_) {
    ++r.samples;
    r.scannable += s.scannable;
    if (s.covered) (s.scannable ? r.covered : r.covered_unscannable)++;
  }
  return r;
}

CoverageResult MeasureCoverage(const cloud::PointCloud& cloud,
                               double tol,
                               std::vector<SurfaceSample>* samples) {
  CoverageAccumulator acc(std::move(*samples), tol);
  acc.Add(cloud);
  *samples = acc.samples();
  return acc.Result();
}

std::vector<uint8_t> CoverageMapPng(const std::vector<SurfaceSample>& samples, double step) {
  POVSCAN_THROW_UNLESS(!samples.empty(), "coverage map", "no surface samples to draw");
  POVSCAN_THROW_UNLESS(step > 0, "coverage map", "sample step must be positive, got ", step);
  Eigen::AlignedBox2d box;
  for (const auto& s : samples) box.extend(Vector2d(s.p.x(), s.p.y()));
  // One cell per sample, centred on it.
  plot::GridMap m;
  m.cell_x = m.cell_y = step;
  m.x_min = box.min().x() - step / 2;
  m.y_min = box.min().y() - step / 2;
  m.nx = static_cast<int>(std::round(box.sizes().x() / step)) + 1;
  m.ny = static_cast<int>(std::round(box.sizes().y() / step)) + 1;
  m.values.assign(static_cast<size_t>(m.nx) * m.ny, std::numeric_limits<float>::quiet_NaN());
  size_t scannable = 0, covered = 0;
  for (const auto& s : samples) {
    const int i = static_cast<int>(std::round((s.p.x() - box.min().x()) / step));
    const int j = static_cast<int>(std::round((s.p.y() - box.min().y()) / step));
    m.at(i, j) = !s.scannable ? 2.f : s.covered ? 0.f : 1.f;
    scannable += s.scannable;
    covered += s.scannable && s.covered;
  }
  plot::MapSpec spec;
  char title[160];
  std::snprintf(title,
                sizeof(title),
                "Coverage (top view): %.2f %% of %zu scannable samples, %g mm apart",
                scannable ? 100.0 * covered / scannable : 0.0,
                scannable,
                step);
  spec.title = title;
  spec.categories = {{"covered", {60, 170, 60}},
                     {"scannable, missed", {220, 40, 40}},
                     {"unscannable", {150, 150, 150}}};
  return plot::EncodeMapPlot(m, spec);
}

void WriteCoverageMap(const std::vector<SurfaceSample>& samples,
                      double step,
                      const std::filesystem::path& png) {
  POVSCAN_THROW_UNLESS(!samples.empty(), png.string(), "no surface samples to draw");
  const std::vector<uint8_t> bytes = CoverageMapPng(samples, step);
  std::ofstream out(png, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  out.close();
  POVSCAN_THROW_UNLESS(out.good(), png.string(), "cannot write image");
}

namespace {

using Cells = std::unordered_map<CellKey, std::vector<size_t>, CellHash>;

// The local normal of each cell: the smallest principal axis of the points in it and its 26
// neighbours (+z where they are fewer than 3).
std::unordered_map<CellKey, Vector3d, CellHash> CellNormals(const Cells& cells,
                                                            const cloud::PointCloud& cloud) {
  std::unordered_map<CellKey, Vector3d, CellHash> normal;
  for (const auto& [k, idx] : cells) {
    Vector3d mean = Vector3d::Zero();
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    int n = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells.find({k.x + dx, k.y + dy, k.z + dz});
          if (it == cells.end()) continue;
          for (size_t i : it->second) {
            mean += cloud[i].p_W;
            S += cloud[i].p_W * cloud[i].p_W.transpose();
            ++n;
          }
        }
    mean /= n;
    S = S / n - mean * mean.transpose();
    Vector3d nz(0, 0, 1);
    if (n >= 3) nz = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(0);
    normal[k] = nz;
  }
  return normal;
}

// Strict order of two points of equal expected error, independent of their order in the cloud.
bool TieBefore(const cloud::CloudPoint& a, const cloud::CloudPoint& b) {
  return std::tie(a.p_W.x(), a.p_W.y(), a.p_W.z(), a.camera, a.column, a.row) <
         std::tie(b.p_W.x(), b.p_W.y(), b.p_W.z(), b.camera, b.column, b.row);
}

}  // namespace

size_t RemoveRedundant(double cell,
                       const Probe& probe,
                       const std::vector<Vector3d>& laser_origin,
                       cloud::PointCloud* cloud) {
  POVSCAN_THROW_UNLESS(cell > 0, "redundancy cell", "must be positive, got ", cell);
  Cells cells;
  for (size_t i = 0; i < cloud->size(); ++i) cells[KeyOf((*cloud)[i].p_W, cell)].push_back(i);
  const auto normal = CellNormals(cells, *cloud);
  std::vector<char> keep(cloud->size(), 0);
  for (const auto& [k, idx] : cells) {
    size_t best = idx[0];
    double best_e = std::numeric_limits<double>::infinity();
    for (size_t i : idx) {
      const auto& q = (*cloud)[i];
      POVSCAN_THROW_UNLESS(q.frame < laser_origin.size(),
                           "cloud",
                           "point of frame ",
                           q.frame,
                           " has no laser origin");
      const double e = cloud::ExpectedPointError(probe, q, laser_origin[q.frame], normal.at(k));
      if (e < best_e || (e == best_e && TieBefore(q, (*cloud)[best]))) {
        best_e = e;
        best = i;
      }
    }
    keep[best] = 1;
  }
  cloud::PointCloud out;
  out.reserve(cells.size());
  for (size_t i = 0; i < cloud->size(); ++i)
    if (keep[i]) out.push_back((*cloud)[i]);
  const size_t removed = cloud->size() - out.size();
  *cloud = std::move(out);
  return removed;
}

}  // namespace povscan::planner
