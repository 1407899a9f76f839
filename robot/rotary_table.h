#pragma once
// The optional rotary table: the workpiece stands on a disc that turns about a vertical axis. The
// table frame T turns with it and coincides with the world W at angle 0, so that the part's own
// geometry (the scene file's `workpiece:`) is written in T, and a part turned by theta stands in
// the world at X_WT(theta) * p_T.

#include <Eigen/Core>

#include "core/pose.h"
#include "core/scene.h"
#include "core/yaml_reader.h"

namespace povscan::robot {

/// `table: { center: [x, y], top: z, radius: r, thickness: t, speed: deg/s, acceleration: deg/s2 }`
struct RotaryTable {
  Eigen::Vector2d center{0, 0};    ///< Where the vertical axis pierces the XY plane, mm.
  double top_z_mm{0};              ///< Height of the table top (the part stands on it), mm.
  double radius_mm{150};           ///< Disc radius, mm.
  double thickness_mm{20};         ///< Disc thickness below the top, mm.
  double speed_deg_s{45};          ///< Turning speed between passes.
  double acceleration_deg_s2{90};  ///< Turning acceleration (0: no limit).

  /// The table frame T, turned by `deg` (counter-clockwise seen from above), in the world.
  RigidTransform X_WT(double deg) const;
  /// The disc as a solid, in T (it is round, so also in W at any angle).
  CylinderSolid Disc() const;
};

/// Loads `table:` (unknown keys are errors).
RotaryTable LoadRotaryTable(const YamlNode& node);

}  // namespace povscan::robot
