#pragma once
// The depth map: the scan's cloud as a height grid over the region, the paper's "depth map image"
// (Fig. 2), and the conservative surface the tools are run on.
//
// A cell's height is the highest point of the cloud that falls in it; a cell no point falls in is
// a hole (kNoHeight, the mask). No height is ever invented below what was measured:
//  - the tools see the grey dilation of the measured heights over (2 g + 1)^2 cells
//    (g = guard_cells, default 1): a cell counts as high as the highest point measured in it or its
//    neighbours. This fills the gaps between scan lines narrower than a cell, and it keeps the tool
//    one cell clear of edges and of the uphill side of slopes between points.
//  - a hole wider than that (an occlusion, a place no pass reached) is avoided: for the tools it
//    is solid up to the highest measured height on its border, so no tool enters it. Its area is
//    reported; what lies inside it is left unmachined.

#include <filesystem>
#include <string>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/ray_caster.h"
#include "machining/height_grid.h"

namespace povscan::machining {

/// The scan's depth map: highest measured point per cell, kNoHeight where nothing was measured.
struct DepthMap {
  HeightGrid height;            ///< The highest point per cell; kNoHeight: a hole (the mask).
  std::vector<uint32_t> count;  ///< Points per cell.
  /// True if some point fell in cell k.
  bool Measured(size_t k) const { return count[k] > 0; }
  /// Area of the cells nothing was measured in, mm^2.
  double HoleArea() const;
};

/// Bins the points of `cloud` inside `region` into cells of `cell` mm. Throws Error (source) if the
/// cloud is empty, no point lies in the region, or the grid passes kMaxGridCells.
DepthMap BuildDepthMap(const cloud::PointCloud& cloud,
                       const Eigen::AlignedBox2d& region,
                       double cell,
                       const std::string& source);

/// The surface the tools are run on, made from a depth map by the conservative rule above.
struct ToolSurface {
  HeightGrid z;               ///< Every cell has a height.
  std::vector<uint8_t> hole;  ///< 1 where no point was measured within the guard (avoided).
  int hole_components{0};     ///< Connected (8-neighbour) areas of such cells.
  double hole_area_mm2{0};    ///< Their area.
};

/// Applies the conservative rule: dilation by `guard_cells`, then every remaining hole is solid up
/// to the highest height on its border. Throws Error (source) if nothing at all was measured.
ToolSurface MakeToolSurface(const DepthMap& map, int guard_cells, const std::string& source);

/// The exact geometry's depth map on the same grid, by casting rays straight down: per cell the
/// highest and lowest of samples x samples rays: at the centres of a samples x samples split of the
/// cell, or with margin_mm > 0 spread edge to edge over the cell grown by the margin on every side
/// (samples = 1: the cell's centre). A ray that meets nothing gives `floor_z` (the machine table).
struct TrueDepth {
  HeightGrid max, min;  ///< Highest and lowest true height over each cell.
};
TrueDepth CastTrueDepth(const RayCaster& truth,
                        const HeightGrid& like,
                        int samples,
                        double floor_z,
                        double margin_mm = 0);

/// The scan's depth map against the truth: per measured cell, its height minus the true surface's
/// highest point inside the cell (3 x 3 rays). A cell whose true height varies by more than step_mm
/// within margin_mm of it (a step through it or along its edge, where a point a hair off binned
/// across the edge puts a wall's height in a floor cell) is counted apart.
struct DepthComparison {
  double rms_mm{0}, max_abs_mm{0}, mean_mm{0};  ///< Over measured cells on smooth surface.
  int cells_compared{0};                        ///< Measured cells with no step at or through them.
  int step_cells{0};          ///< Measured cells at a step (not in the figures above).
  double step_max_abs_mm{0};  ///< The largest |scan - truth| among those.
  double hole_area_mm2{0};    ///< Area of the cells nothing was measured in.
  double step_mm{0.05};       ///< A cell whose true height varies more is at a step ...
  double margin_mm{0.05};     ///< ... within this distance of the cell.
};
DepthComparison CompareDepth(const DepthMap& scan,
                             const RayCaster& truth,
                             double floor_z,
                             double step_mm = 0.05,
                             double margin_mm = 0.05);

/// Writes DIR/depth.tif (32-bit float heights in mm, NaN in holes), DIR/depth.png (the 16-bit
/// grey-level image: 0 = hole, 1..65535 = z_min..z_max) and DIR/depth.yaml (the sidecar: origin,
/// cell, size, the grey scale). Both images carry the same figures in their metadata
/// (povscan:origin_x, povscan:origin_y, povscan:cell_mm, povscan:z_min_mm, povscan:z_max_mm).
void WriteDepthMap(const DepthMap& map, const std::filesystem::path& dir);

/// Reads a depth.tif written by WriteDepthMap (heights, holes and the grid from its metadata).
HeightGrid ReadDepthTiff(const std::filesystem::path& file);

}  // namespace povscan::machining
