// ScoreCloud (dataset/score.h).

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "core/error.h"
#include "dataset/score.h"

namespace povscan::dataset {
namespace fs = std::filesystem;
using Eigen::Vector3d;

double CloudScore::Coverage() const {
  return truth_points ? static_cast<double>(covered) / truth_points : 0;
}

namespace {

// Valid true points hashed into cubic cells of `cell` mm.
class PointGrid {
 public:
  PointGrid(double cell) : cell_(cell) {}
  void Add(uint32_t index, const Vector3d& p) { cells_[Key(Cell(p))].push_back(index); }
  // Calls visit(index) for every point in the 3 x 3 x 3 cells around p.
  template <typename Visit>
  void Near(const Vector3d& p, const Visit& visit) const {
    const Eigen::Vector3i c = Cell(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (uint32_t i : it->second) visit(i);
        }
  }

 private:
  Eigen::Vector3i Cell(const Vector3d& p) const { return (p / cell_).array().floor().cast<int>(); }
  static int64_t Key(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x() & 0x1FFFFF) << 42) |
           (static_cast<int64_t>(c.y() & 0x1FFFFF) << 21) | static_cast<int64_t>(c.z() & 0x1FFFFF);
  }
  double cell_;
  std::unordered_map<int64_t, std::vector<uint32_t>> cells_;
};

}  // namespace

CloudScore ScoreCloud(const std::vector<Vector3d>& points,
                      const DatasetTruth& t,
                      const CloudScoreParams& params) {
  CloudScore s;
  s.params = params;
  s.points = points.size();
  // The reach of the search: every true point within `cell` of a cloud point is visited.
  const double cell = std::max(1.0, params.coverage_mm);
  PointGrid grid(cell);
  std::vector<const cloud::TruthCrossing*> truth;
  for (const auto& image : t.crossings)
    for (const auto& column : image)
      for (const auto& c : column)
        if (c.flag == cloud::TruthFlag::kValid) {
          grid.Add(static_cast<uint32_t>(truth.size()), c.p_W);
          truth.push_back(&c);
        }
  s.truth_points = truth.size();
  std::vector<char> covered(truth.size(), 0);
  std::vector<double> errors;
  errors.reserve(points.size());
  const double cover_sq = params.coverage_mm * params.coverage_mm;
  for (const Vector3d& p : points) {
    double best = cell * cell;
    const cloud::TruthCrossing* nearest = nullptr;
    grid.Near(p, [&](uint32_t i) {
      const double d = (truth[i]->p_W - p).squaredNorm();
      if (d <= cover_sq) covered[i] = 1;
      if (d < best) {
        best = d;
        nearest = truth[i];
      }
    });
    errors.push_back(nearest ? nearest->n_W.dot(p - nearest->p_W)
                             : std::numeric_limits<double>::quiet_NaN());
  }
  for (char c : covered) s.covered += c;
  s.errors = cloud::SummarizeErrors(errors, params.outlier_mm);
  return s;
}

}  // namespace povscan::dataset
