#pragma once
// Kinematics of the Adept Viper s650 and s850, 6-axis vertical articulated arms with a spherical
// wrist. Dimensions are Adept's published link lengths as used by ViSP's vpViper650/vpViper850
// (Inria Lagadic, which drives real Vipers through Adept's controller): a1 = 75, d1 = 335,
// a2 = 270 (s650) / 365 (s850), a3 = 90, d4 = 295 (s650) / 405 (s850), d6 = 80 mm, and Adept's
// software joint limits. The forward kinematics is ViSP's vpViper::get_fMe:
//   X_BF = [ Rz(q1) Ry(q2 + q3) Rz(q4) Ry(q5) Rz(q6) | W + d6 z_F ],
//   W = Rz(q1) ( (a1, 0, d1) + Ry(q2) (a2, 0, 0) + Ry(q2 + q3) (-a3, 0, d4) ),
// with the base frame B at the mounting surface, z up, and the flange frame F's z along the tool
// axis. At all-zero joints the upper arm is horizontal along +x and the forearm points up.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/pose.h"

namespace povscan::robot {

/// Six joint angles in degrees.
using Joints = std::array<double, 6>;

/// One arm model.
struct ArmModel {
  std::string name;
  double a1, d1, a2, a3, d4, d6;  ///< mm
  Joints lower, upper;            ///< Joint limits, degrees.
};

/// "viper_s650" or "viper_s850"; throws Error(source, ...) for other names.
ArmModel ArmByName(const std::string& name, const std::string& source = "robot.model");

/// The flange pose in the base frame.
RigidTransform ForwardKinematics(const ArmModel& arm, const Joints& q_deg);

/// Which of the eight closed-form solutions.
struct Branch {
  bool front{true};     ///< Shoulder: wrist centre in front of joint 1's axis (else reaching back).
  bool elbow_up{true};  ///< Elbow above the shoulder-wrist line.
  bool wrist_flip{false};  ///< Joint 5 negative (the wrist's mirror solution).
  /// E.g. "front/elbow-up/noflip".
  std::string Name() const;
};

/// Singularities found while solving; a solution near one is still returned, and flagged.
struct Singularity {
  bool shoulder{false};  ///< Wrist centre within 1 mm of joint 1's axis: q1 is free.
  bool elbow{false};     ///< Arm within margin of fully stretched or folded: the elbows meet.
  bool wrist{false};     ///< q5 within margin of 0 or 180: q4 and q6 turn about one axis.
  /// True if any of the three.
  bool Any() const { return shoulder || elbow || wrist; }
};

/// One inverse-kinematics solution.
struct IkSolution {
  Joints q;  ///< Degrees, each brought into its limits by +/-360 when possible.
  Branch branch;
  bool within_limits{false};
  Singularity singular;
};

/// Every closed-form solution (up to eight) for the flange pose X_BF; empty if out of reach.
/// `margin_deg` is how close to a singularity counts as singular.
std::vector<IkSolution> InverseKinematics(const ArmModel& arm,
                                          const RigidTransform& X_BF,
                                          double margin_deg = 1.0);

/// The solution within limits nearest (max-abs joint difference) to `previous`, optionally only on
/// `branch`; returns false if there is none. Keeps a trajectory on one branch and continuous.
bool NearestSolution(const std::vector<IkSolution>& solutions,
                     const Joints& previous,
                     const Branch* branch,
                     IkSolution* out);

}  // namespace povscan::robot
