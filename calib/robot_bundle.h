#pragma once
// Calibration with the robot's poses in the loop: every camera's intrinsics and distortion, the
// cameras' poses relative to camera 0, camera 0 on the flange (hand-eye) and the fixed target in
// the robot base, refined together by minimising the reprojection error of every detected feature
// over every station (Koide and Menegatti 2019, "General hand-eye calibration based on
// reprojection error minimization", IEEE RA-L 4(2), eq. 4; Strobl and Hirzinger 2006, "Optimal
// hand-eye calibration", IROS). The target's pose at station i is not a free unknown as in Zhang's
// method but X_CkT = (X_FC0 X_C0Ck)^-1 X_BF_i^-1 X_BT, with X_BF_i the robot's flange pose: twelve
// pose unknowns instead of six per view, which separates the principal point and the distortion
// from the views' tilts and depths.

#include <optional>
#include <vector>

#include "calib/estimation.h"

namespace povscan::calib {

/// The observations and the starting point of the refinement.
struct RobotBundleProblem {
  std::vector<RigidTransform> X_BF;  ///< The flange in the robot base, per station.
  /// views[k][i]: camera k's detection at station i, if it found the whole target.
  std::vector<std::vector<std::optional<TargetView>>> views;
  std::vector<CameraModel> cameras;  ///< Starting intrinsics and distortion (X_PC ignored).
  RigidTransform X_FC0{RigidTransform::Identity()};  ///< Starting camera 0 in the flange.
  std::vector<RigidTransform> X_C0C;  ///< Starting camera k in camera 0 (entry 0: identity).
  RigidTransform X_BT{RigidTransform::Identity()};  ///< Starting target in the base.
};

/// What is refined.
struct RobotBundleParams {
  bool refine_intrinsics{false};  ///< fx, fy, cx, cy and the distortion too; off: poses only.
  /// Hold k3 at 0 (OpenCV's CALIB_FIX_K3): over a narrow field (r^6 below 1e-3 at the sensor's
  /// corners) k3 is indistinguishable from k1, k2 and the principal point.
  bool fix_k3{true};
  int max_iterations{100};  ///< Levenberg-Marquardt iterations.
};

/// The refined calibration.
struct RobotBundleResult {
  std::vector<CameraModel> cameras;  ///< Intrinsics and distortion (X_PC left identity).
  RigidTransform X_FC0{RigidTransform::Identity()};
  std::vector<RigidTransform> X_C0C;
  RigidTransform X_BT{RigidTransform::Identity()};
  std::vector<double> rms_px;  ///< Reprojection RMS per camera.
  int iterations{0};
  /// Camera k's target pose at station i through the refined chain.
  RigidTransform TargetInCamera(size_t k, const RigidTransform& X_BF) const;
};

/// Levenberg-Marquardt (Marquardt 1963, "An algorithm for least-squares estimation of nonlinear
/// parameters", SIAM J. Appl. Math. 11) on the reprojection residuals, central-difference
/// Jacobian, Marquardt's diagonal scaling. Throws Error at `source` without observations.
RobotBundleResult RefineWithRobotPoses(const RobotBundleProblem& problem,
                                       const RobotBundleParams& params,
                                       const std::string& source);

}  // namespace povscan::calib
