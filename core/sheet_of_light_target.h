#pragma once
// The 3D calibration object of a one-scan sheet-of-light calibration, after HALCON's
// create_sheet_of_light_calib_object (a base plate carrying a ramp and a truncated pyramid;
// https://www.mvtec.com/doc/halcon/12/en/create_sheet_of_light_calib_object.html). The target
// frame T: origin at the centre of the plate's top face, x across the plate (along the laser
// line when scanned), y along the scan, z up; the plate lies in z in [-thickness, 0].

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/pose.h"
#include "core/scene.h"
#include "core/yaml_reader.h"

namespace povscan {

/// A ramp plus a truncated pyramid on a base plate, every dimension exact (mm).
struct SheetOfLightTarget {
  double plate_width_mm{48};     ///< Along x_T: must fit the laser line.
  double plate_length_mm{70};    ///< Along y_T: the scan direction.
  double plate_thickness_mm{5};  ///< Below z_T = 0.
  double ramp_length_mm{24};     ///< Along y_T, from y_T = -length/2 + margin.
  double ramp_low_mm{2};         ///< Height at x_T = -width/2 + margin.
  double ramp_high_mm{14};       ///< Height at x_T = +width/2 - margin (rises across the line).
  double pyramid_base_mm{26};    ///< Square base side, centred at x_T = 0.
  double pyramid_top_mm{10};     ///< Square top side.
  double pyramid_height_mm{12};  ///< Top above the plate.
  double margin_mm{4};           ///< Plain plate around and between the two solids.
  double albedo{0.6};            ///< Lambertian reflectance (a matte grey part).
  RigidTransform X_WT{RigidTransform::Identity()};  ///< The target in the world.

  /// The solids in the world frame: the plate, the ramp and the pyramid, each a closed mesh.
  std::vector<MeshSolid> Solids_W() const;
  /// Every face triangle of Solids_W() as three world-frame vertices (the surface the stripe's
  /// points must meet).
  std::vector<std::array<Eigen::Vector3d, 3>> Triangles_W() const;
  /// The pyramid's centre on the plate, in T.
  Eigen::Vector2d PyramidCentre_T() const;
};

/// Loads a `target:` block of `sheet_of_light:` (the fields above by name, `pose: {xyz, ypr}`),
/// checking that the ramp and the pyramid fit on the plate side by side along y, every length is
/// within kMaxTargetSideMm (core/calibration_target.h) and the posed target lies in the world.
SheetOfLightTarget LoadSheetOfLightTarget(const YamlNode& node);

}  // namespace povscan
