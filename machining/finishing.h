#pragma once
// Raster finishing with the drop-cutter (machining/drop_cutter.h): lines along x, step_over apart
// in y, a drop point every sample_step mm; consecutive lines are joined along the region's edge by
// dropped points too (a zig-zag that never leaves the surface). A line's points are thinned by
// Toolpath::FeedAlong: never below a dropped point, at most 0.0001 mm above it.
//
// The analytic scallop a ball of radius R leaves between lines s apart on a flat is
//   h = R - sqrt(R^2 - (s / 2)^2),
// and its mean height over one step (the area under the cusp divided by s) is
//   h_mean = R - (1 / s) ((s / 2) sqrt(R^2 - s^2 / 4) + R^2 asin(s / (2 R))).

#include <Eigen/Geometry>
#include <vector>

#include "machining/cam_params.h"
#include "machining/depth_map.h"
#include "machining/toolpath.h"

namespace povscan::machining {

/// What finishing computed.
struct FinishingResult {
  Toolpath path;            ///< The moves, from safe height back to safe height.
  int lines{0};             ///< Raster lines.
  int points_per_line{0};   ///< Drop points per line.
  double x0{0}, y0{0};      ///< The first line's first drop point.
  double x1{0};             ///< A line's last drop point (the region's edge).
  double sample_step{0};    ///< mm between drop points along a line (as used).
  double step_over{0};      ///< mm between lines.
  std::vector<float> cl_z;  ///< Every drop point's tip height, line by line (before thinning).
  std::vector<uint8_t> over_hole;  ///< Per drop point: 1 if the tool's footprint meets a hole.
};

/// Plans the raster over `region` on `surface`. Throws Error (naming max_path_points) if the drop
/// points would pass `max_points`, predicted before any is computed.
FinishingResult PlanFinishing(const ToolSurface& surface,
                              const FinishingParams& params,
                              const Eigen::AlignedBox2d& region,
                              double safe_z,
                              int64_t max_points,
                              int threads = 0);

/// How far one raster's cutter locations lie from another's (the same region and parameters):
/// per drop point of `a`, the 3D distance to `b`'s cutter-location surface (its drop points joined
/// into two triangles per quad of neighbouring points), and the vertical difference.
struct ClDistance {
  int64_t points{0};             ///< Drop points compared.
  double max_mm{0}, rms_mm{0};   ///< 3D distance.
  Eigen::Vector2d max_at{0, 0};  ///< Where the largest is (XY).
  double vertical_max_mm{0};     ///< Largest |z_a - z_b| at the same XY.
};

/// Compares the drop points of `a` where `use` (one flag per drop point, empty: all) is 1.
ClDistance CompareCutterLocations(const FinishingResult& a,
                                  const FinishingResult& b,
                                  const std::vector<uint8_t>& use = {});

/// The analytic scallop height and its mean over one step for a ball of `radius` at `step_over`.
double ScallopHeight(double radius, double step_over);
double ScallopMean(double radius, double step_over);

}  // namespace povscan::machining
