#include "planner/height_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace povscan::planner {

using Eigen::Vector2d;
using Eigen::Vector3d;

Grid Grid::Over(const Vector2d& lo, const Vector2d& hi, const Vector2d& cell) {
  POVSCAN_THROW_UNLESS(
      cell.minCoeff() > 0, "grid", "cell size must be positive, got ", cell.transpose());
  Grid g;
  g.origin = lo;
  g.cell = cell;
  g.nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell.x() - 1e-9)));
  g.ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell.y() - 1e-9)));
  return g;
}

int Grid::IndexOf(double x, double y) const {
  const int i = static_cast<int>(std::floor((x - origin.x()) / cell.x()));
  const int j = static_cast<int>(std::floor((y - origin.y()) / cell.y()));
  if (i < 0 || j < 0 || i >= nx || j >= ny) return -1;
  return j * nx + i;
}

Vector2d Grid::Centre(int k) const {
  return origin + cell.cwiseProduct(Vector2d(k % nx + 0.5, k / nx + 0.5));
}

HeightMap BuildHeightMap(const cloud::PointCloud& cloud, const Grid& grid, int full_count) {
  HeightMap m;
  m.grid = grid;
  m.z.assign(grid.Size(), std::numeric_limits<double>::quiet_NaN());
  m.count.assign(grid.Size(), 0);
  for (const auto& q : cloud) {
    const int k = grid.IndexOf(q.p_W.x(), q.p_W.y());
    if (k < 0) continue;
    ++m.count[k];
    m.z[k] = std::isnan(m.z[k]) ? q.p_W.z() : std::max(m.z[k], q.p_W.z());
  }
  m.confidence.resize(grid.Size());
  for (int k = 0; k < grid.Size(); ++k)
    m.confidence[k] = std::min(1.0, static_cast<double>(m.count[k]) / full_count);
  return m;
}

MeshSolid HeightMap::ToMesh(double floor_z) const {
  const int nx = grid.nx, ny = grid.ny;
  std::vector<double> h = z;
  bool any = false;
  for (double v : h) any = any || !std::isnan(v);
  POVSCAN_THROW_UNLESS(any, "height map", "no cell was measured");
  // Each unmeasured area takes the lowest measured height on its border.
  for (const Hole& hole : FindHoles(*this, 1)) {
    double low = std::numeric_limits<double>::infinity();
    for (int k : hole.cells) {
      const int i = k % nx, j = k / nx;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= nx || q[1] >= ny) continue;
        const double v = z[q[1] * nx + q[0]];
        if (!std::isnan(v)) low = std::min(low, v);
      }
    }
    for (int k : hole.cells) h[k] = low;
  }
  // Vertices at cell centres, plus a skirt at floor_z around the border.
  MeshSolid m;
  m.source = "stage-1 height map";
  for (int k = 0; k < nx * ny; ++k) {
    const Vector2d c = grid.Centre(k);
    m.vertices.emplace_back(c.x(), c.y(), h[k]);
  }
  auto id = [&](int i, int j) { return j * nx + i; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      m.triangles.emplace_back(id(i, j), id(i + 1, j), id(i + 1, j + 1));
      m.triangles.emplace_back(id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  // Skirt: each border vertex gets a twin at floor_z; quads between them.
  std::vector<int> ring;
  for (int i = 0; i < nx; ++i) ring.push_back(id(i, 0));
  for (int j = 1; j < ny; ++j) ring.push_back(id(nx - 1, j));
  for (int i = nx - 2; i >= 0; --i) ring.push_back(id(i, ny - 1));
  for (int j = ny - 2; j > 0; --j) ring.push_back(id(0, j));
  const int base = static_cast<int>(m.vertices.size());
  for (int v : ring) m.vertices.emplace_back(m.vertices[v].x(), m.vertices[v].y(), floor_z);
  const int n = static_cast<int>(ring.size());
  for (int r = 0; r < n; ++r) {
    const int a = ring[r], b = ring[(r + 1) % n], a2 = base + r, b2 = base + (r + 1) % n;
    m.triangles.emplace_back(a, a2, b2);
    m.triangles.emplace_back(a, b2, b);
  }
  return m;
}

std::vector<Hole> FindHoles(const HeightMap& map, int min_cells) {
  const Grid& g = map.grid;
  std::vector<int> label(g.Size(), -1);
  std::vector<Hole> out;
  for (int start = 0; start < g.Size(); ++start) {
    if (map.Measured(start) || label[start] >= 0) continue;
    Hole h;
    std::vector<int> stack{start};
    label[start] = 1;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      h.cells.push_back(k);
      const int i = k % g.nx, j = k / g.nx;
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : nb) {
        if (q[0] < 0 || q[1] < 0 || q[0] >= g.nx || q[1] >= g.ny) continue;
        const int kk = q[1] * g.nx + q[0];
        if (map.Measured(kk) || label[kk] >= 0) continue;
        label[kk] = 1;
        stack.push_back(kk);
      }
    }
    if (static_cast<int>(h.cells.size()) < min_cells) continue;
    h.min = h.max = g.Centre(h.cells[0]);
    for (int k : h.cells) {
      h.min = h.min.cwiseMin(g.Centre(k));
      h.max = h.max.cwiseMax(g.Centre(k));
    }
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace povscan::planner
