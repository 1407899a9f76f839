#pragma once
// The arm along a scan: every laser frame's probe pose becomes a flange pose, then a joint vector
// by inverse kinematics, chosen so that the trajectory stays continuous and on one branch within
// each pass. A plan that cannot be followed is refused with the first offending frame and why.

#include <filesystem>
#include <string>
#include <vector>

#include "core/yaml_reader.h"
#include "robot/kinematics.h"
#include "robot/scan_path.h"

namespace povscan::robot {

/// Where the robot stands: `robot: { model: viper_s650, pose: { xyz, ypr } }` in a scene file.
struct RobotPlacement {
  ArmModel arm;                                     ///< The model.
  RigidTransform X_WB{RigidTransform::Identity()};  ///< Robot base in the world.
  double singularity_margin_deg{5};                 ///< Refuse poses closer than this.
};

/// Loads `robot:`.
RobotPlacement LoadRobotPlacement(const YamlNode& node);

/// The arm at one laser frame.
struct ArmSample {
  double time_s{0};
  int pass{0};
  VPlusLocation flange;  ///< Flange location in the robot base frame (what V+ would report).
  Joints q;              ///< Degrees.
  double table_deg{0};   ///< Rotary-table angle at the frame (0 without a table).
};

/// The joint trajectory and its margins.
struct ArmPlan {
  std::vector<ArmSample> samples;    ///< One per frame.
  std::string branch;                ///< The branch of the first pass.
  double min_wrist_margin_deg{180};  ///< Smallest |q5| (and |180 - |q5||) along the scan.
  double min_limit_margin_deg{360};  ///< Smallest distance of any joint to its limit.
};

/// Plans the joints for `plan`, the probe mounted on the flange by X_FP. Throws Error naming the
/// first frame that is out of reach, outside the joint limits, or too near a singularity.
ArmPlan PlanArm(const RobotPlacement& robot, const RigidTransform& X_FP, const ScanPlan& plan);

/// Writes `time_s,pass,x..roll (flange V+),j1..j6,table_deg` for every frame.
void WriteJointCsv(const ArmPlan& arm, const std::filesystem::path& file);

/// Writes a V+-style listing of the motion: MOVES to each pass's start and end at the scan speed.
void WriteVPlusListing(const ArmPlan& arm,
                       const ScanPlan& plan,
                       double speed_mm_s,
                       const std::filesystem::path& file);

}  // namespace povscan::robot
