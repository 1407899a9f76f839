#pragma once
// The approximate model that stage 1 builds: a height map over the scan region with a confidence
// per cell, the occluded areas (connected unmeasured cells), and a triangle mesh of it that the
// planner ray-casts to predict what a pass would measure.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/scene.h"

namespace povscan::planner {

/// A regular XY grid over a region.
struct Grid {
  Eigen::Vector2d origin{0, 0};  ///< Corner of cell (0, 0).
  Eigen::Vector2d cell{1, 1};    ///< Cell size along x and y, mm.
  int nx{0}, ny{0};
  /// The grid over [lo, hi] with cells of `cell` (x, y) mm.
  static Grid Over(const Eigen::Vector2d& lo,
                   const Eigen::Vector2d& hi,
                   const Eigen::Vector2d& cell);
  /// The smaller cell side.
  double MinCell() const { return cell.minCoeff(); }
  /// Cell index of XY p, or -1 outside.
  int IndexOf(double x, double y) const;
  /// Centre of cell k.
  Eigen::Vector2d Centre(int k) const;
  /// Cells in all.
  int Size() const { return nx * ny; }
};

/// Heights and confidence per cell.
struct HeightMap {
  Grid grid;
  std::vector<double> z;   ///< Height per cell (CellHeight); NaN where nothing was measured.
  std::vector<int> count;  ///< Points per cell.
  std::vector<double> confidence;  ///< 0 (no point) to 1 (at least `full_count` points).

  /// Whether cell k was measured.
  bool Measured(int k) const { return count[k] > 0; }
  /// A closed-enough triangle mesh of the surface for ray casting: each connected unmeasured area
  /// takes the lowest measured height on its border (an occluded strip lies beside the wall that
  /// hides it, on the lower level); a skirt closes the border down to `floor_z`. With
  /// `flat_cells` each cell is flat at its own height, with walls between (no corner smoothing).
  MeshSolid ToMesh(double floor_z, bool flat_cells = false) const;
};

/// Writes `map` as a PNG figure (plot/map_plot.h): the height of each measured cell on a colour
/// bar in mm, unmeasured cells red, axes in mm, `title` above. Throws Error if it cannot write.
void WriteHeightMapPlot(const HeightMap& map,
                        const std::string& title,
                        const std::filesystem::path& png);

/// Which of a cell's points gives its height.
enum class CellHeight {
  kHighest,  ///< The highest: a wall's cell stands at its top (stage 1's map).
  kLowest,   ///< The lowest: the map lies behind every point (stage 2's profile-mesh backstop).
};

/// Bins `cloud` (XY of each point) into `grid`; confidence = min(1, count / full_count).
HeightMap BuildHeightMap(const cloud::PointCloud& cloud,
                         const Grid& grid,
                         int full_count = 2,
                         CellHeight height = CellHeight::kHighest);

/// A connected area of unmeasured cells: an occlusion (or a place the passes did not reach).
struct Hole {
  std::vector<int> cells;    ///< Grid indices.
  Eigen::Vector2d min, max;  ///< XY bounds of their centres.
};

/// The 4-connected components of unmeasured cells, those of at least `min_cells` cells.
std::vector<Hole> FindHoles(const HeightMap& map, int min_cells = 3);

}  // namespace povscan::planner
