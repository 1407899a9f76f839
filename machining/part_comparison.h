#pragma once
// The machined surface (the simulated stock) against the true part, cell by cell on the
// simulation grid: gouges, the residual where the scan saw the part, scallops on flats, and what
// roughing left.

#include <Eigen/Core>
#include <vector>

#include "machining/depth_map.h"
#include "machining/height_grid.h"

namespace povscan::machining {

/// Statistics of (machined - true) over a set of cells.
struct ResidualStats {
  int64_t cells{0};
  double rms_mm{0}, mean_mm{0}, max_mm{0};  ///< max: the largest (machined - true).
};

/// Gouges: where the tool removed material of the part (true - machined > 0).
struct GougeStats {
  double max_mm{0};          ///< The deepest cut into the part (0: none).
  Eigen::Vector2d at{0, 0};  ///< Where, XY.
  int64_t cells_over{0};     ///< Cells cut deeper than the tolerance.
  double tolerance_mm{0.02};
};

/// Gouges of `machined` into `truth` (same grid).
GougeStats Gouges(const HeightGrid& machined, const HeightGrid& truth, double tolerance_mm);

/// (machined - true) over the cells where mask is 1 (all cells if mask is empty).
ResidualStats Residual(const HeightGrid& machined,
                       const HeightGrid& truth,
                       const std::vector<uint8_t>& mask = {});

/// Scallop (cusp) heights of a machined surface finished by raster lines along x: per cell where
/// mask is 1, its height above the lowest machined height within `window_mm` along y (the bottoms
/// of the grooves on both sides when window_mm is the step-over). Independent of any offset of
/// the whole surface, such as a scan's bias.
ResidualStats CuspHeights(const HeightGrid& machined,
                          const std::vector<uint8_t>& mask,
                          double window_mm);

/// 1 where the true surface is flat (varies by at most `tolerance_mm`) over the square of
/// half-side `radius_mm` around the cell: there the analytic scallop applies.
std::vector<uint8_t> FlatAreas(const HeightGrid& truth, double radius_mm, double tolerance_mm);

/// 1 where the cell of `coarse` holding the fine cell's centre has `coarse_mask` 1 (e.g. the depth
/// map's observed cells, ObservedFootprints with radius 0).
std::vector<uint8_t> SeenMask(const HeightGrid& fine,
                              const HeightGrid& coarse,
                              const std::vector<uint8_t>& coarse_mask);

/// Per depth-map cell: 1 if every cell within `radius_mm` of it was observed, i.e. measured or in
/// a gap between measured cells no wider than 2 guard_cells (the mask's morphological closing
/// with the guard's square). Areas the scan missed (occlusions) and their surroundings are 0.
std::vector<uint8_t> ObservedFootprints(const DepthMap& map, int guard_cells, double radius_mm);

/// a AND b, cell by cell.
std::vector<uint8_t> Both(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

/// 1 where |a - b| <= tolerance_mm (e.g. where the truth-based machining reached the part).
std::vector<uint8_t> Within(const HeightGrid& a, const HeightGrid& b, double tolerance_mm);

/// The volume between `machined` and `truth` (machined above), mm^3.
double VolumeAbove(const HeightGrid& machined, const HeightGrid& truth);

}  // namespace povscan::machining
