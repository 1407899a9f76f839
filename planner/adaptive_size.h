#pragma once
// The size of the adaptive strategy's work, predicted from the configuration before stage 1
// flies (core/work_limits.h): the planning and stage-1 grids, stage 1's passes and frames (upper
// bounds: the next-pass rule advances at least a quarter of the line's half width per pass), the
// supplementary and stage-2 candidates, the plan choice's raster passes, the rays their predictions
// cast, and stage 2's cover table.
// Each check names the key whose reset to its default shrinks the prediction most.

#include <vector>

#include "core/work_limits.h"
#include "planner/adaptive.h"

namespace povscan::planner {

/// The adaptive strategy's work on a context, predicted.
struct AdaptiveSize {
  double grid_cells{0};                ///< The planning grid (cell_mm over the region).
  double stage1_grid_cells{0};         ///< Stage 1's height map.
  double stage1_passes{0};             ///< Upper bound.
  double stage1_frames{0};             ///< Upper bound (every stage-1 pass the region's length).
  double stage2_pass_frames{0};        ///< Lower bound of one stage-2 pass: its shortest cut.
  double supplementary_candidates{0};  ///< For the 12 largest occlusions.
  double stage2_candidates{0};         ///< Offsets x heights x tilts x directions.
  double cover_cells{0};               ///< Stage-2 candidates x planning-grid cells.
  /// With plan_choice: cost, the passes of the rasters the choice predicts (along each candidate
  /// axis at every overlap of kRasterOverlaps, at the scan's standoff); 0 with two_stage.
  double raster_passes{0};
  double ray_casts{0};  ///< Laser rays of every candidate's prediction (the rasters' too).
};

/// The cells of Grid::Over(lo, hi, cell) without building it (any size; inf if cell is 0).
double GridCells(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, const Eigen::Vector2d& cell);

/// Throws Error unless the planning grid of `cell_mm` over `scan`'s region is within
/// `scan.budget` (MakeContext calls it before building the grid); `cell_key` names the cell size.
void CheckGridSize(const robot::ScanParams& scan, double cell_mm, const std::string& cell_key);

/// Predicts the adaptive strategy's work on `ctx`.
AdaptiveSize PredictAdaptiveSize(const PlanningContext& ctx);

/// Throws Error (CheckWork) if any predicted size exceeds `ctx.scan.budget`. Run before stage 1.
void CheckAdaptiveSize(const PlanningContext& ctx);

/// The supplementary candidates' part of CheckAdaptiveSize (SupplementaryPass runs it).
void CheckSupplementarySize(const PlanningContext& ctx);

/// The stage-2 part of CheckAdaptiveSize: candidates, the plan choice's raster passes, the cover
/// table and their predictions' rays (PlanStage2 runs it before generating a candidate).
void CheckStage2Size(const PlanningContext& ctx);

/// Throws Error if the plan through `passes` (stage 1, supplementary and stage 2, as flown) is
/// larger than `ctx.scan.budget`, naming the stage's speed or frame rate, or the motion limits.
void CheckPassesSize(const PlanningContext& ctx,
                     const std::vector<robot::PassSpec>& passes,
                     const std::optional<robot::RotaryTable>& table);

}  // namespace povscan::planner
