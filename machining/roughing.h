#pragma once
// Z-level roughing: the paper's "iso parametric machining toolpaths by interpolating between image
// points of equal grey levels" (Borangiu et al. 2008, Fig. 2), made safe by offsetting the part
// first.
//
// For the tool of radius R and a stock allowance a, the drop-cutter of a tool of radius R + a,
// raised by a, gives the envelope E(x, y): the lowest tip height at (x, y) that keeps the tool at
// least a from the part (exact for a ball, where it is the normal offset; for a flat end the
// allowance is a horizontally on walls and vertically on floors). At a z-level z the tool centre
// may go where E <= z: the iso-level contour E = z of that grey-level image is the part's contour
// offset by R + a, found on the grid with OpenCV's contours. A level also takes in the positions
// where E lies up to step_down / 2 above z and rides over them at E (never below it), so that a
// floor the scan measured with noise is cleared whole rather than in patches. The level is cleared
// by contour- parallel rings: the boundaries of {distance to the forbidden cells >= k * step_over},
// k = 0, 1,
// ...; every allowed cell then lies within step_over of a ring, so step_over <= R leaves no
// island uncut. Levels go down by step_down from the stock's top, the last at the lowest E.
//
// A pocket the tool cannot enter, a connected area below some level where the part lies more than
// the allowance below that level and no allowed tool position exists, is reported with its size
// and left unmachined: the tool is never driven into it.

#include <Eigen/Geometry>
#include <vector>

#include "machining/cam_params.h"
#include "machining/depth_map.h"
#include "machining/toolpath.h"

namespace povscan::machining {

/// One z-level of the roughing.
struct RoughingLevel {
  double z{0};            ///< Tip height, mm.
  int rings{0};           ///< Closed contours cut at this level.
  double allowed_mm2{0};  ///< Area where the tool centre may go at this level.
};

/// A pocket the tool does not fit.
struct Pocket {
  Eigen::AlignedBox2d box;  ///< XY extent of the pocket at `level_z`.
  double level_z{0};        ///< The highest level at which no tool position reaches into it.
  double width_mm{0};       ///< Diameter of its largest inscribed circle at that level (+-1 cell).
  double floor_z{0};        ///< The lowest surface inside it.
  double area_mm2{0};       ///< Its area at that level.
  /// One sentence: where, how wide, which tool, left unmachined.
  std::string Describe(const Tool& tool) const;
};

/// What roughing computed.
struct RoughingResult {
  Toolpath path;                      ///< The moves, from safe height back to safe height.
  std::vector<RoughingLevel> levels;  ///< Top first.
  std::vector<Pocket> unreachable;    ///< Pockets the tool does not fit (left unmachined).
  /// The offset contours of every level (XY, mm): the iso-level lines E = z, for pictures.
  std::vector<std::vector<Eigen::Vector2d>> outlines;
};

/// Plans z-level roughing of `surface` from a stock whose top is `stock_top` (mm), with the
/// retract plane at `safe_z`. Throws Error past `max_moves` moves or 100 000 levels.
RoughingResult PlanRoughing(const ToolSurface& surface,
                            const RoughingParams& params,
                            double allowance,
                            double stock_top,
                            double safe_z,
                            int64_t max_moves,
                            int threads = 0);

/// The tip heights of `tool` over `surface` keeping `allowance` from it (the envelope E above).
HeightGrid OffsetEnvelope(const HeightGrid& surface,
                          const Tool& tool,
                          double allowance,
                          int threads);

/// One closed loop of cell centres (XY, mm), the last point equal to the first.
struct Ring {
  int k{0};  ///< 0: the level's outline (the offset contour); k: k step-overs inside it.
  std::vector<Eigen::Vector2d> points;
};

/// The contour-parallel rings that clear `allowed` (1 = the tool centre may go there, row-major
/// over `grid`'s cells), outermost first.
std::vector<Ring> ClearingRings(const std::vector<uint8_t>& allowed,
                                const HeightGrid& grid,
                                double step_over);

/// The pockets below `levels` that a tool with envelope `envelope` cannot reach into (see above);
/// the levels should reach down to the surface's lowest point.
std::vector<Pocket> UnreachablePockets(const HeightGrid& surface,
                                       const HeightGrid& envelope,
                                       double allowance,
                                       const std::vector<double>& levels);

/// The pockets of `surface` that `tool`, keeping `allowance` from the part, cannot enter, looked
/// for at levels `step_down` apart from `stock_top` down to the surface's lowest point.
std::vector<Pocket> PocketsTooNarrowFor(const HeightGrid& surface,
                                        const Tool& tool,
                                        double allowance,
                                        double stock_top,
                                        double step_down,
                                        int threads = 0);

/// The z-levels from `stock_top` down by `step_down` to `lowest` (the envelope's lowest point), and
/// first `highest` (the part's top plateau) when it lies within the first step.
std::vector<double> RoughingLevels(double lowest,
                                   double highest,
                                   double stock_top,
                                   double step_down);

}  // namespace povscan::machining
