#pragma once
// The estimators of a probe calibration: intrinsics and distortion (Zhang's method through
// cv::calibrateCamera), the stereo pose between the cameras, the laser plane (RANSAC, then least
// squares), and hand-eye (cv::calibrateHandEye, five methods).

#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/probe.h"

namespace povscan::calib {

/// One view of a planar target: its features in the target frame and where they were found.
struct TargetView {
  std::vector<Eigen::Vector3d> p_T;  ///< Feature points in the target frame (z = 0).
  std::vector<Eigen::Vector2d> uv;   ///< Their detections, px.
};

/// What cv::calibrateCamera estimated for one camera.
struct IntrinsicsResult {
  Eigen::Matrix3d K{Eigen::Matrix3d::Identity()};
  LensDistortion distortion;         ///< k1, k2, p1, p2, k3.
  double rms_px{0};                  ///< Reprojection RMS over all views.
  std::vector<RigidTransform> X_CT;  ///< The target in the camera, per view.
  std::vector<double> view_rms_px;   ///< Reprojection RMS per view.
};

/// Zhang's method (Zhang 2000, "A flexible new technique for camera calibration", IEEE PAMI 22)
/// as cv::calibrateCamera implements it, all five distortion coefficients free. Throws Error
/// (at `source`) with fewer than 3 views.
IntrinsicsResult CalibrateIntrinsics(const std::vector<TargetView>& views,
                                     int width,
                                     int height,
                                     const std::string& source);

/// The camera model of an estimate (pose left at identity).
CameraModel ModelOf(const IntrinsicsResult& r, const CameraModel& like);

/// The target's pose in a calibrated camera from one view (cv::solvePnP, iterative).
RigidTransform TargetPose(const CameraModel& camera, const TargetView& view);

/// Camera 1 in camera 0 from views both cameras saw (same index in both lists): the mean of the
/// per-view relative poses of the two cameras' PnP poses. Writes the RMS of camera 1's features
/// reprojected through camera 0's poses and the estimate.
RigidTransform StereoPose(const CameraModel& cam0,
                          const CameraModel& cam1,
                          const std::vector<TargetView>& views0,
                          const std::vector<TargetView>& views1,
                          double* rms_px);

/// A plane n . p + d = 0, |n| = 1.
using Plane = Eigen::Hyperplane<double, 3>;

/// RANSAC parameters for the plane fit.
struct PlaneFitParams {
  double inlier_mm{0.05};  ///< Largest distance of an inlier.
  int iterations{500};     ///< Random three-point samples.
  uint64_t seed{1};        ///< Seed of the sampler (runs repeat exactly).
};

/// The fitted plane with its support.
struct PlaneFit {
  Plane plane{Eigen::Vector3d::UnitY(), 0};
  size_t inliers{0};  ///< Points within inlier_mm of the final plane.
  double rms_mm{0};   ///< RMS distance of the inliers.
};

/// RANSAC (Fischler and Bolles 1981, "Random sample consensus", CACM 24(6)) over three-point
/// planes, then the total least-squares plane of the inliers: through their centroid, normal the
/// right singular vector of the smallest singular value of the centred points (Eberly,
/// "Least squares fitting of data", 2008, sec. 4). Throws Error at `source` with fewer than 3
/// points or no plane.
PlaneFit FitPlane(const std::vector<Eigen::Vector3d>& points,
                  const PlaneFitParams& params,
                  const std::string& source);

/// The points where the rays of stripe samples (u, v) of `camera` meet the target plane z_T = 0
/// of a target at X_CT (camera frame). Samples whose ray misses the plane are skipped.
std::vector<Eigen::Vector3d> StripeOnTarget(const CameraModel& camera,
                                            const std::vector<Eigen::Vector2d>& samples,
                                            const RigidTransform& X_CT);

/// OpenCV's hand-eye methods (cv::HandEyeCalibrationMethod).
enum class HandEyeMethod { kTsai, kPark, kHoraud, kAndreff, kDaniilidis };
/// All five, in OpenCV's order.
constexpr std::array<HandEyeMethod, 5> kHandEyeMethods{HandEyeMethod::kTsai,
                                                       HandEyeMethod::kPark,
                                                       HandEyeMethod::kHoraud,
                                                       HandEyeMethod::kAndreff,
                                                       HandEyeMethod::kDaniilidis};
/// Tsai, Park, Horaud, Andreff, Daniilidis (the papers cv::calibrateHandEye cites).
const char* HandEyeMethodName(HandEyeMethod method);

/// The camera C in the flange F (X_FC) from flange poses X_BF (flange in the robot base) and the
/// target's poses X_CT seen at the same stations: AX = XB solved by cv::calibrateHandEye.
/// Throws Error at `source` with fewer than 3 stations; nullopt when the method's solver fails
/// (OpenCV throws for near-degenerate motions, Tsai's and Daniilidis's more readily).
std::optional<RigidTransform> SolveHandEye(const std::vector<RigidTransform>& X_BF,
                                           const std::vector<RigidTransform>& X_CT,
                                           HandEyeMethod method,
                                           const std::string& source);

/// Camera 0 in the calibrated probe frame: the designed pose X_PC0 corrected by the least rotation
/// that takes the estimated laser plane (in camera 0) to y_P = 0, about the design origin's foot
/// on it. The probe frame is a convention no image shows (docs/calibration.md, step 6).
RigidTransform ProbeFrameFromPlane(const Plane& plane_C0, const RigidTransform& X_PC0);

/// Rotation angle of R_a^T R_b, degrees.
double AngleBetweenDeg(const Eigen::Matrix3d& R_a, const Eigen::Matrix3d& R_b);

}  // namespace povscan::calib
