#pragma once
// The arm along a scan: every laser frame's probe pose becomes a flange pose, then a joint vector
// by inverse kinematics, chosen so that the trajectory stays continuous and on one branch within
// each pass. A plan that cannot be followed is refused with the first offending frame and why.

#include <filesystem>
#include <string>
#include <vector>

#include "core/yaml_reader.h"
#include "robot/collision.h"
#include "robot/kinematics.h"
#include "robot/scan_path.h"

namespace povscan::robot {

/// Where the robot stands: `robot: { model: viper_s650, pose: { xyz, ypr } }` in a scene file.
struct RobotPlacement {
  ArmModel arm;                                     ///< The model.
  RigidTransform X_WB{RigidTransform::Identity()};  ///< Robot base in the world.
  double singularity_margin_deg{5};                 ///< Refuse poses closer than this.
  double clearance_mm{5};  ///< Refuse poses where the arm or probe comes closer to the part.
};

/// Loads `robot:`.
RobotPlacement LoadRobotPlacement(const YamlNode& node);

/// The arm at one laser frame.
struct ArmSample {
  double time_s{0};
  int pass{0};
  VPlusLocation tool;    ///< Tool (probe) location in the robot base frame: flange * TOOL,
                         ///< what V+ reports with the probe's TOOL transform set.
  VPlusLocation flange;  ///< Flange location in the robot base frame (no TOOL).
  Joints q;              ///< Degrees.
  double table_deg{0};   ///< Rotary-table angle at the frame (0 without a table).
};

/// The joint trajectory and its margins.
struct ArmPlan {
  std::vector<ArmSample> samples;    ///< One per frame.
  std::string branch;                ///< The branch of the first pass.
  VPlusLocation tool_transform;      ///< X_FP as a V+ TOOL transform.
  double min_wrist_margin_deg{180};  ///< Smallest |q5| (and |180 - |q5||) along the scan.
  double min_limit_margin_deg{360};  ///< Smallest distance of any joint to its limit.
};

/// Plans the joints for `plan`, the probe mounted on the flange by X_FP: each pass on one branch,
/// the nearest to the arm's joints of those that hold for the whole pass. Throws Error naming the
/// first frame that is out of reach, outside the joint limits, or too near a singularity.
ArmPlan PlanArm(const RobotPlacement& robot, const RigidTransform& X_FP, const ScanPlan& plan);

/// The closest approach along a whole scan.
struct ClearanceReport {
  Clearance closest;      ///< Distance, body and obstacle.
  double time_s{0};       ///< When.
  int frame{-1};          ///< The frame, or -1 during a transit.
  int poses_checked{0};   ///< Frames plus transit samples.
  int poses_measured{0};  ///< Of those, the poses whose distance was computed.
  double margin_mm{0};    ///< The margin it was checked against.
};

/// Which poses CheckClearance measures the distance at.
enum class ClearanceQuery {
  kEveryPose,  ///< Every pose: the report's closest approach is exact.
  /// Only poses that could be closer than the margin: a pose is skipped when the last measured
  /// distance, less how far any point of the bodies has moved since, stays above the margin. The
  /// same poses fail (or none); the closest approach is the least of the measured ones.
  kWhereMarginCouldFail,
};

/// Checks the probe housing (in P) and, with a robot, the arm's capsules against `world` (the
/// part in the table frame) at every frame of `plan` and every `step_s` along its transits.
/// Throws Error naming the first pose closer than `margin_mm` (the body, the obstacle and the
/// distance). `arm` gives the frames' joints; transits are solved nearest to them. `query` says
/// at which poses the distance is measured.
ClearanceReport CheckClearance(const ScanPlan& plan,
                               const OrientedBox& housing_P,
                               const CollisionWorld& world,
                               double margin_mm,
                               const RobotPlacement* robot = nullptr,
                               const RigidTransform& X_FP = RigidTransform::Identity(),
                               const ArmPlan* arm = nullptr,
                               double step_s = 0.02,
                               ClearanceQuery query = ClearanceQuery::kEveryPose);

/// Writes `time_s,pass,tool x..roll,flange x..roll,j1..j6,table_deg` for every frame (V+
/// locations in the robot base frame: mm, degrees, Z-Y-Z).
void WriteJointCsv(const ArmPlan& arm, const std::filesystem::path& file);

/// Writes a V+-style listing of the motion: the TOOL transform, then MOVES of the tool to each
/// pass's start and end at the scan speed.
void WriteVPlusListing(const ArmPlan& arm,
                       const ScanPlan& plan,
                       double speed_mm_s,
                       const std::filesystem::path& file);

}  // namespace povscan::robot
