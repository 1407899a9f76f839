#pragma once
// The one place where povscan's right-handed world (x, y, z up, mm) meets POV-Ray's left-handed
// frame (x right, y up, z forward). Swapping y and z flips handedness; nothing else in povscan
// converts coordinates for POV-Ray. tests/core/pov_frame_test.cc checks it, and the projection
// agreement test checks it end to end against real renders.

#include <Eigen/Geometry>

namespace povscan {

/// The y/z swap S between the world and POV-Ray coordinates (its own inverse).
inline Eigen::Matrix3d PovSwap() {
  Eigen::Matrix3d S;
  S << 1, 0, 0, 0, 0, 1, 0, 1, 0;
  return S;
}

/// A point or direction in the world expressed in POV-Ray coordinates: (x, z, y).
inline Eigen::Vector3d PovFromWorld(const Eigen::Vector3d& v_W) {
  return Eigen::Vector3d(v_W.x(), v_W.z(), v_W.y());
}

/// The inverse of PovFromWorld (the swap is its own inverse).
inline Eigen::Vector3d WorldFromPov(const Eigen::Vector3d& v_Pov) {
  return Eigen::Vector3d(v_Pov.x(), v_Pov.z(), v_Pov.y());
}

/// The affine map taking coordinates in frame F (pose X_WF in the world) to POV-Ray coordinates:
/// p_Pov = S * X_WF * p_F, with S the y/z swap. Used for patterns defined in a body frame.
inline Eigen::Affine3d PovFromFrame(const Eigen::Isometry3d& X_WF) {
  const Eigen::Matrix3d S = PovSwap();
  Eigen::Affine3d A = Eigen::Affine3d::Identity();
  A.linear() = S * X_WF.linear();
  A.translation() = S * X_WF.translation();
  return A;
}

/// A world motion X (p_W -> X p_W) acting on points already in POV-Ray coordinates:
/// p_Pov -> S X S p_Pov. Moves objects that were written in POV coordinates (the workpiece
/// include turned by the rotary table).
inline Eigen::Affine3d PovMotion(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d S = PovSwap();
  Eigen::Affine3d A = Eigen::Affine3d::Identity();
  A.linear() = S * X.linear() * S;
  A.translation() = S * X.translation();
  return A;
}

}  // namespace povscan
