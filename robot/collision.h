#pragma once
// Collision and clearance checks of the arm, the probe and the rotary table against the
// workpiece, with FCL (the Flexible Collision Library, Pan, Chitta & Manocha, ICRA 2012) distance
// queries. The arm's envelope is a chain of capsules sized from its DH lengths and placed by
// forward kinematics; the probe is a box around its laser origin, its cameras and the flange.
//
// A body whose distance to an obstacle is below the clearance margin collides. FCL's distance is
// signed for two primitives; against a triangle mesh a body wholly inside reads as a positive
// distance, so the bodies' reference points are also tested for being inside the workpiece.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/probe.h"
#include "core/scene.h"
#include "robot/kinematics.h"

namespace povscan::robot {

/// A capsule: the segment a-b grown by `radius`.
struct Capsule {
  std::string name;      ///< "base", "upper_arm", ...
  Eigen::Vector3d a, b;  ///< End points.
  double radius{10};     ///< mm
};

/// The arm's envelope at joints q, in the robot base frame: base column, shoulder, upper arm,
/// elbow, forearm and wrist capsules. Radii (85, 70, 60, 55, 45, 40 mm) are rough envelopes of
/// Adept's s650 outline drawing, used for both models.
std::vector<Capsule> ArmCapsules(const ArmModel& arm, const Joints& q_deg);

/// An oriented box in a frame: centre pose and half extents.
struct OrientedBox {
  RigidTransform X{RigidTransform::Identity()};  ///< Box frame (centred) in its parent.
  Eigen::Vector3d half{10, 10, 10};              ///< Half extents, mm.
};

/// The probe's housing in the probe frame: the box around O, the camera centres and the flange
/// origin, grown by `margin_mm`.
OrientedBox ProbeHousing(const Probe& probe, double margin_mm = 20);

/// What a clearance query found.
struct Clearance {
  double distance_mm{1e300};  ///< Smallest body-obstacle distance (negative: penetration).
  std::string body;           ///< Which body ("probe", "forearm", ...).
  std::string obstacle;       ///< Which obstacle ("workpiece part 2 (box)", "table", ...).
  bool inside{false};         ///< The body's reference point is inside the workpiece.
};

/// The obstacles: the workpiece's solids (and the table's disc), in one frame.
class CollisionWorld {
 public:
  /// `names[i]` labels `solids[i]` in messages; missing names become "workpiece part i".
  explicit CollisionWorld(const Workpiece& workpiece, std::vector<std::string> names = {});
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// The smallest distance from any of the capsules or the box (all in the obstacles' frame) to
  /// any obstacle.
  Clearance Query(const std::vector<Capsule>& capsules, const OrientedBox& box) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace povscan::robot
