#pragma once
// The probe's field of view in the laser plane (Borangiu et al. 2008, section 3 and Fig. 3): the
// trapezoid between the near and far range, whose sides meet at the apex O' (not the laser
// origin O), and what the probe can measure of a profile cut by the laser plane: a point is
// measured only if the laser reaches it from O and at least one camera sees it inside the
// trapezoid.
//
// Coordinates are the paper's, attached to the probe: x = x_P (along the laser line), y = -z_P
// (up; the probe looks down). Camera visibility is judged from each camera centre projected into
// the laser plane, which is exact for surfaces that do not change along y_P over the baseline
// (extruded profiles, such as a raster pass across straight walls) and an approximation otherwise.

#include <vector>

#include "core/probe.h"
#include "planner/transform_t.h"

namespace povscan::planner {

/// The trapezoid and the centres seen from.
struct FovTrapezoid {
  double near_mm{71}, far_mm{242};               ///< Depth range along z_P.
  double half_near_mm{15.5}, half_far_mm{41.5};  ///< Half widths at near and far.
  Point2 apex{0, 30.9};                          ///< O' (the sides' meeting point).
  Point2 laser{0, 0};                            ///< O, the laser origin.
  std::vector<Point2> cameras;                   ///< Camera centres projected into the plane.

  /// Whether p lies inside the trapezoid (boundary included).
  bool Contains(const Point2& p) const;
  /// The right side's angle at the apex from straight down (the left one is its negative).
  double SideAngle() const;
  /// The upper-left corner: the near range's left end.
  Point2 UpperLeft() const { return {-half_near_mm, -near_mm}; }
  /// Half width at `depth` along z_P (the sides' line, also outside the depth range).
  double HalfWidthAt(double depth) const;
  /// The part at or beyond `depth` (nothing can be nearer, e.g. above a part's known top): the
  /// near range moves down to it, the sides and the apex stay.
  FovTrapezoid CutAbove(double depth) const;
};

/// The trapezoid of `probe` (camera 0's field of view; the design makes both cameras alike).
FovTrapezoid MakeFovTrapezoid(const Probe& probe);

/// Why a profile vertex is or is not measured.
struct PlaneVisibility {
  std::vector<bool> in_trapezoid, laser_reaches, camera_sees;  ///< Per vertex.
  std::vector<bool> measured;                                  ///< All three (at least one camera).
};

/// Judges every vertex of `profile` (paper coordinates of the probe, in order along x).
PlaneVisibility Visibility(const FovTrapezoid& fov, const std::vector<Point2>& profile);

/// The paper's rule for the next stage-1 pass: its trapezoid's upper-left corner takes the
/// horizontal coordinate of the last point detected in the previous pass. Returns the next pass's
/// centre (laser origin) across the passes, for passes advancing towards +x. Pass the trapezoid
/// cut at the part's top (CutAbove) when the part cannot reach the near range.
double NextPassCentre(double last_detected_x, const FovTrapezoid& fov);

}  // namespace povscan::planner
