#pragma once
// Where a camera sees the laser stripe mirrored in a shiny part (camera-side interreflection, a
// "ghost" stripe; docs/materials.md). The truth of TrueStripe holds only the surface points the
// sheet lights directly; a detection at a ghost's row is a false detection of a named kind.

#include <Eigen/Core>
#include <vector>

#include "core/pose.h"
#include "core/probe.h"
#include "core/ray_caster.h"
#include "core/scene.h"

namespace povscan::cloud {

/// One expected ghost in a sensor column: the pixel ray meets a part that reflects first, and the
/// ray mirrored there meets, as its first hit, a surface point in the laser plane that the sheet
/// lights (inside the fan, facing and in sight of the laser origin O).
struct GhostCrossing {
  double v{0};               ///< Subpixel row at which the camera sees the lit point mirrored.
  Eigen::Vector3d p_W;       ///< The lit point seen in the mirror.
  Eigen::Vector3d mirror_W;  ///< Where the pixel ray meets the mirror.
  int mirror_part{-1};       ///< Workpiece::parts index of the mirror.
  /// The mirror's reflectance times the lit point's relative irradiance (as
  /// TruthCrossing::irradiance): the ghost's brightness relative to a direct stripe on a surface
  /// of the same albedo.
  double strength{0};
};

/// The expected ghosts of camera `cam` at probe pose X_WP, per sensor column, rows
/// [first_row, last_row] (last_row < 0: the sensor's last). One bounce only: the mirrored ray's
/// first hit is the lit point (POV-Ray traces more bounces; their images are weaker by another
/// factor of the reflectance). Each column's rows are sampled at `row_step_px`; where the mirrored
/// ray's hit crosses the laser plane between two samples on the same mirror and lit part the row
/// is found by bisection, and kept if the crossing lies within 1e-6 mm of the plane (a jump from
/// one face to another is no crossing). Empty columns everywhere if no part reflects. Throws Error
/// unless row_step_px is in (0, 16].
std::vector<std::vector<GhostCrossing>> ExpectedGhosts(const Probe& probe,
                                                       int cam,
                                                       const RigidTransform& X_WP,
                                                       const Workpiece& workpiece,
                                                       const RayCaster& truth,
                                                       int first_row,
                                                       int last_row,
                                                       double row_step_px = 1.0);

}  // namespace povscan::cloud
