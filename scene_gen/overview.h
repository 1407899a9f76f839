#pragma once
// Overview pictures for teaching: a third, fixed camera sees the arm, the probe, the laser sheet,
// the part and the rotary table, as POV-Ray scene text. Geometry comes in in the world frame; the
// one world -> POV-Ray conversion is core/pov_frame.h's.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/probe.h"
#include "core/yaml_reader.h"
#include "robot/collision.h"
#include "robot/rotary_table.h"

namespace povscan::scene_gen {

/// `overview:` in a scene file: the fixed camera and how often it takes a picture.
struct OverviewParams {
  std::optional<Eigen::Vector3d> position;  ///< Camera centre, world mm (default: from bounds).
  std::optional<Eigen::Vector3d> look_at;   ///< Point at the image centre (default: the middle).
  double fov_deg{45};                       ///< Horizontal field of view.
  int width{640}, height{480};              ///< Pixels.
  int every{0};                             ///< One picture per this many frames; 0: none.
};

/// Loads `overview:` (unknown keys are errors).
OverviewParams LoadOverviewParams(const YamlNode& node);

/// The OpenCV-convention camera of `params` (x right, y down, z along the view), with defaults
/// chosen to frame the axis-aligned box `frame_W` from the front right and above.
CameraModel OverviewCamera(const OverviewParams& params, const Eigen::AlignedBox3d& frame_W);

/// What one overview picture shows.
struct OverviewState {
  RigidTransform X_WP;                ///< The probe.
  double table_deg{0};                ///< The table's angle (turns the part).
  std::vector<robot::Capsule> arm_W;  ///< The arm's links in the world (empty: no arm).
  robot::OrientedBox housing_P;       ///< The probe's housing in P.
};

/// The .pov text: `workpiece_include` declares Povscan_Workpiece in the table frame (it includes
/// the table's disc, if any); the scene turns it by the table angle.
std::string OverviewScene(const CameraModel& camera,
                          const Probe& probe,
                          const OverviewState& state,
                          const std::optional<robot::RotaryTable>& table,
                          double floor_z_mm,
                          const std::string& workpiece_include);

}  // namespace povscan::scene_gen
