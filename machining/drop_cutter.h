#pragma once
// The drop-cutter on a height grid, after OpenCAMLib's drop-cutter (A. Wallin, ocl::PointDropCutter
// and BatchDropCutter: the cutter, axis vertical, is lowered at a given XY until it first touches
// the surface; the result is the cutter-location point, the lowest tip height that clears it).
//
// Here the surface is a grid whose every cell is a solid square column up to its height. For a
// column whose square lies at horizontal distance d from the tool axis (d = 0 if the axis passes
// over it), within the tool radius R:
//   flat end: tip >= h
//   ball end: tip >= h - R + sqrt(R^2 - d^2)   (the sphere of centre tip + R touches the column's
//                                              top edge or face nearest to the axis)
// and the drop height is the largest of these over the columns under the tool. Outside the grid
// the edge cells are continued (edge replication): what lies beyond the region is never assumed
// lower than its edge.

#include "machining/cam_params.h"
#include "machining/height_grid.h"

namespace povscan::machining {

/// Drops one tool onto one surface.
class DropCutter {
 public:
  /// `surface` must have a height in every cell; it is referenced, not copied.
  DropCutter(const HeightGrid& surface, const Tool& tool);

  /// The lowest tip height at (x, y) at which the tool intersects no column.
  double Drop(double x, double y) const;

  /// The drop height at every cell centre of the surface (the tool's envelope surface), computed
  /// with a precomputed kernel on `threads` threads (0: every core).
  HeightGrid Envelope(int threads = 0) const;

  /// The tool.
  const Tool& tool() const { return tool_; }

 private:
  const HeightGrid& surface_;
  Tool tool_;
};

}  // namespace povscan::machining
