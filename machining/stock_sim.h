#pragma once
// Stock removal on a fine height grid (a "z-map" or dexel simulation): the stock is a height per
// cell, and every move lowers each cell to the lowest point the tool's surface reaches over the
// cell's centre while the tip moves straight from one position to the next.
//
// Exact per move: with the tip moving from A to B, s the distance along the XY projection, u the
// XY unit direction, m = dz/ds the slope, a cell centre q at along-distance s_q and perpendicular
// distance p from the line (p <= R), R_p = sqrt(R^2 - p^2):
//   ball: z(q) = min over s in [0, L], |s - s_q| <= R_p of  A_z + m s + R - sqrt(R_p^2 - (s -
//   s_q)^2),
//         convex in s, so the minimum is the unconstrained one, s = s_q - m R_p / sqrt(1 + m^2),
//         clamped to the interval;
//   flat: z(q) = the lower end of A_z + m s over that interval.
// A rapid move that lowers the stock is a crash; it is counted, not hidden.

#include <vector>

#include "machining/cam_params.h"
#include "machining/height_grid.h"
#include "machining/toolpath.h"

namespace povscan::machining {

/// What sweeping a toolpath did.
struct SweepStats {
  int64_t moves{0};              ///< Moves swept.
  int64_t rapid_cuts{0};         ///< Cells a rapid move cut into (should be 0).
  double rapid_cut_depth_mm{0};  ///< The deepest of those cuts.
  double removed_mm3{0};         ///< Volume of stock removed.
};

/// Lowers `stock` along the moves of one tool, starting at `start` (the tip's position before the
/// first move), on `threads` threads (0: every core; each owns a band of rows).
SweepStats SweepTool(const std::vector<Move>& moves,
                     const Tool& tool,
                     const Eigen::Vector3d& start,
                     HeightGrid* stock,
                     int threads = 0);

/// The lowest point of `tool`'s surface above XY point q while its tip moves straight from a to b;
/// +infinity when the tool never covers q.
double LowestOver(const Tool& tool,
                  const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b,
                  const Eigen::Vector2d& q);

}  // namespace povscan::machining
