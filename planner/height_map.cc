#include "planner/height_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "plot/map_plot.h"

namespace povscan::planner {

using Eigen::Vector2d;
using Eigen::Vector3d;

Grid Grid::Over(const Vector2d& lo, const Vector2d& hi, const Vector2d& cell) {
  POVSCAN_THROW_UNLESS(
      cell.minCoeff() > 0, "grid", "cell size must be positive, got ", cell.transpose());
  // Callers check the cell count against the work limits first (planner/adaptive_size.h); this
  // only keeps the indices within int.
  const double nx = std::max(1.0, std::ceil((hi.x() - lo.x()) / cell.x() - 1e-9));
  const double ny = std::max(1.0, std::ceil((hi.y() - lo.y()) / cell.y() - 1e-9));
  POVSCAN_THROW_UNLESS(nx * ny <= std::numeric_limits<int>::max(),
                       "grid",
                       nx,
                       " x ",
                       ny,
                       " cells of ",
                       cell.transpose(),
                       " mm do not fit one grid");
  Grid g;
  g.origin = lo;
  g.cell = cell;
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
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

HeightMap BuildHeightMap(const cloud::PointCloud& cloud,
                         const Grid& grid,
                         int full_count,
                         CellHeight height) {
  HeightMap m;
  m.grid = grid;
  m.z.assign(grid.Size(), std::numeric_limits<double>::quiet_NaN());
  m.count.assign(grid.Size(), 0);
  for (const auto& q : cloud) {
    const int k = grid.IndexOf(q.p_W.x(), q.p_W.y());
    if (k < 0) continue;
    ++m.count[k];
    const double z = q.p_W.z();
    m.z[k] = std::isnan(m.z[k])               ? z
             : height == CellHeight::kHighest ? std::max(m.z[k], z)
                                              : std::min(m.z[k], z);
  }
  m.confidence.resize(grid.Size());
  for (int k = 0; k < grid.Size(); ++k)
    m.confidence[k] = std::min(1.0, static_cast<double>(m.count[k]) / full_count);
  return m;
}

MeshSolid HeightMap::ToMesh(double floor_z, bool flat_cells) const {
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
  // Each cell is a quad over its own footprint. A corner's height is the mean of the cells
  // around it that lie within a step of this cell's height, so the surface is continuous where
  // it is smooth and breaks into a vertical wall at the cell edge where it steps (a mould's wall
  // stays within a cell of where it was measured instead of becoming a slope). Walls close the
  // breaks between neighbours, and a skirt the border, down to floor_z.
  const double step = 2 * grid.cell.maxCoeff();
  auto at = [&](int i, int j) { return h[j * nx + i]; };
  // Height of cell (i, j) at its corner (ci, cj) (corner indices 0..nx, 0..ny).
  auto corner = [&](int i, int j, int ci, int cj) {
    const double own = at(i, j);
    if (flat_cells) return own;
    double sum = 0;
    int n = 0;
    for (int jj = cj - 1; jj <= cj; ++jj)
      for (int ii = ci - 1; ii <= ci; ++ii) {
        if (ii < 0 || jj < 0 || ii >= nx || jj >= ny) continue;
        const double v = at(ii, jj);
        if (std::abs(v - own) <= step) {
          sum += v;
          ++n;
        }
      }
    return sum / n;
  };
  MeshSolid m;
  m.source = "stage-1 height map";
  auto vertex = [&](int ci, int cj, double z) {
    m.vertices.emplace_back(
        grid.origin.x() + ci * grid.cell.x(), grid.origin.y() + cj * grid.cell.y(), z);
    return static_cast<int>(m.vertices.size()) - 1;
  };
  // The four corner vertices of each cell: (i, j), (i+1, j), (i+1, j+1), (i, j+1).
  std::vector<std::array<int, 4>> quad(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto& q = quad[j * nx + i];
      q = {vertex(i, j, corner(i, j, i, j)),
           vertex(i + 1, j, corner(i, j, i + 1, j)),
           vertex(i + 1, j + 1, corner(i, j, i + 1, j + 1)),
           vertex(i, j + 1, corner(i, j, i, j + 1))};
      m.triangles.emplace_back(q[0], q[1], q[2]);
      m.triangles.emplace_back(q[0], q[2], q[3]);
    }
  // A wall between edge (a, b) of one side and (a2, b2) of the other, where they differ.
  auto wall = [&](int a, int b, int a2, int b2) {
    if (m.vertices[a].z() == m.vertices[a2].z() && m.vertices[b].z() == m.vertices[b2].z()) return;
    m.triangles.emplace_back(a, a2, b2);
    m.triangles.emplace_back(a, b2, b);
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const auto& q = quad[j * nx + i];
      if (i + 1 < nx) {
        const auto& r = quad[j * nx + i + 1];
        wall(q[1], q[2], r[0], r[3]);
      }
      if (j + 1 < ny) {
        const auto& r = quad[(j + 1) * nx + i];
        wall(q[3], q[2], r[0], r[1]);
      }
      // Skirt along the grid's border.
      auto skirt = [&](int a, int b) {
        const Eigen::Vector3d pa = m.vertices[a], pb = m.vertices[b];
        m.vertices.emplace_back(pa.x(), pa.y(), floor_z);
        m.vertices.emplace_back(pb.x(), pb.y(), floor_z);
        const int b2 = static_cast<int>(m.vertices.size()) - 1, a2 = b2 - 1;
        m.triangles.emplace_back(a, a2, b2);
        m.triangles.emplace_back(a, b2, b);
      };
      if (i == 0) skirt(q[3], q[0]);
      if (i == nx - 1) skirt(q[1], q[2]);
      if (j == 0) skirt(q[0], q[1]);
      if (j == ny - 1) skirt(q[2], q[3]);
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

void WriteHeightMapPlot(const HeightMap& hm,
                        const std::string& title,
                        const std::filesystem::path& png) {
  plot::GridMap m;
  m.x_min = hm.grid.origin.x();
  m.y_min = hm.grid.origin.y();
  m.cell_x = hm.grid.cell.x();
  m.cell_y = hm.grid.cell.y();
  m.nx = hm.grid.nx;
  m.ny = hm.grid.ny;
  m.values.resize(hm.z.size());
  for (size_t k = 0; k < hm.z.size(); ++k) m.values[k] = static_cast<float>(hm.z[k]);
  plot::MapSpec spec;
  spec.title = title;
  spec.scale_label = "z (mm)";
  spec.empty = plot::MapCategory{"unmeasured", {220, 40, 40}};
  plot::WriteMapPlot(m, spec, png);
}

}  // namespace povscan::planner
