#pragma once
// A regular XY grid of heights, the one raster type of machining/: depth maps, tool envelopes and
// the stock of the removal simulation. Heights are float (4e-6 mm resolution at 35 mm), so a
// 200 x 200 mm map at 0.25 mm cells takes 2.5 MB.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace povscan::machining {

/// The most cells any grid of machining/ may hold (256 MB of heights). Every grid a configuration
/// sizes is predicted with CheckedCellCount and refused past this before it is allocated.
inline constexpr int64_t kMaxGridCells = 64'000'000;

/// NaN: a cell with no height (nothing measured there).
inline constexpr float kNoHeight = std::numeric_limits<float>::quiet_NaN();

/// Heights over a regular grid, world frame (mm, z up). Cell (i, j) is column i along x and row j
/// along y; it covers [origin + (i, j) * cell, origin + (i + 1, j + 1) * cell).
struct HeightGrid {
  Eigen::Vector2d origin{0, 0};  ///< The corner of cell (0, 0): its lowest x and y, mm.
  double cell{1};                ///< Cell side, mm.
  int nx{0}, ny{0};              ///< Columns (along x) and rows (along y).
  std::vector<float> z;          ///< Row-major heights, mm; kNoHeight where unknown.

  /// A grid of nx x ny cells of side `cell` from `origin`, every height `fill`. Throws Error
  /// (source) past kMaxGridCells.
  static HeightGrid Make(const Eigen::Vector2d& origin,
                         double cell,
                         int nx,
                         int ny,
                         float fill,
                         const std::string& source);
  /// The grid covering `region` with cells of side `cell` (the last row and column may reach past
  /// its far edge), every height `fill`.
  static HeightGrid Over(const Eigen::AlignedBox2d& region,
                         double cell,
                         float fill,
                         const std::string& source);

  /// Cells in all.
  size_t Size() const { return z.size(); }
  /// Index of cell (i, j) in z.
  size_t Index(int i, int j) const { return static_cast<size_t>(j) * nx + i; }
  /// Height of cell (i, j).
  float& At(int i, int j) { return z[Index(i, j)]; }
  float At(int i, int j) const { return z[Index(i, j)]; }
  /// Height of the cell nearest to (i, j) inside the grid (edge replication).
  float Clamped(int i, int j) const;
  /// Centre of cell (i, j).
  Eigen::Vector2d Centre(int i, int j) const {
    return origin + cell * Eigen::Vector2d(i + 0.5, j + 0.5);
  }
  /// Column / row holding x / y (may lie outside [0, nx) / [0, ny)).
  int ColumnOf(double x) const { return static_cast<int>(std::floor((x - origin.x()) / cell)); }
  int RowOf(double y) const { return static_cast<int>(std::floor((y - origin.y()) / cell)); }
  /// True if (i, j) is a cell of the grid.
  bool Contains(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  /// The XY box the cells cover.
  Eigen::AlignedBox2d Extent() const { return {origin, origin + cell * Eigen::Vector2d(nx, ny)}; }
  /// Area of one cell, mm^2.
  double CellArea() const { return cell * cell; }
};

/// Cells of a grid over `region` at `cell` mm, predicted without allocating; throws Error (source)
/// if the cell is not positive or the count passes kMaxGridCells.
int64_t CheckedCellCount(const Eigen::AlignedBox2d& region, double cell, const std::string& source);

/// Runs body(j) for every row j in [0, rows) on up to `threads` threads (0: the machine's cores);
/// the first exception is rethrown after all threads stop.
void ParallelRows(int rows, int threads, const std::function<void(int)>& body);

}  // namespace povscan::machining
