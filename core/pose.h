#pragma once
// Rigid transforms and Adept V+ locations.
// Transforms are named by their frames (Drake style): X_AB is the pose of frame B in frame A, so
// p_AQ = X_AB * p_BQ. A V+ location is (x, y, z, yaw, pitch, roll) in mm and degrees with the
// Euler Z-Y-Z convention of Adept controllers: R = Rz(yaw) * Ry(pitch) * Rz(roll).

#include <Eigen/Geometry>
#include <string>

namespace povscan {

/// A rigid transform in mm (Eigen isometry: rotation + translation).
using RigidTransform = Eigen::Isometry3d;

/// An Adept V+ location: translation in mm, Z-Y-Z Euler angles in degrees.
struct VPlusLocation {
  double x{0}, y{0}, z{0};           ///< mm
  double yaw{0}, pitch{0}, roll{0};  ///< degrees, R = Rz(yaw) Ry(pitch) Rz(roll)
};

/// Converts degrees to radians.
constexpr double DegToRad(double deg) { return deg * 0.017453292519943295; }
/// Converts radians to degrees.
constexpr double RadToDeg(double rad) { return rad * 57.29577951308232; }

/// The rotation Rz(yaw) Ry(pitch) Rz(roll), angles in degrees.
Eigen::Matrix3d RotationFromZyz(double yaw_deg, double pitch_deg, double roll_deg);

/// The transform of a V+ location.
RigidTransform ToTransform(const VPlusLocation& location);

/// The V+ location of a transform. Pitch is in [0, 180]; yaw and roll in (-180, 180]. At gimbal
/// lock (pitch 0 or 180) roll is set to 0 and yaw carries the whole rotation about z.
VPlusLocation ToVPlus(const RigidTransform& X);

/// Formats a location as "x y z yaw pitch roll" with the given precision.
std::string FormatVPlus(const VPlusLocation& location, int precision = 4);

}  // namespace povscan
