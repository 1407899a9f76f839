#pragma once
// A one-scan sheet-of-light calibration on a known 3D target, povscan's counterpart of HALCON's
// calibrate_sheet_of_light (one scan of a ramp and a truncated pyramid, one RMS figure;
// https://www.mvtec.com/doc/halcon/1805/en/calibrate_sheet_of_light.html). HALCON estimates the
// sensor relative to the object and the object's movement; here the flange poses come from the
// robot and the target's pose in the world is known (placed on a fixture), so what is estimated
// is each camera on the flange, the laser plane and optionally intrinsics: the unknowns povscan's
// reconstruction needs (the tool transform included).

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "calib/estimation.h"
#include "core/probe.h"
#include "core/yaml_reader.h"

namespace povscan::calib {

/// One laser frame seen by one camera: the flange pose the robot reported, and the stripe.
struct SheetOfLightProfile {
  int camera{0};                                    ///< Index into the cameras.
  RigidTransform X_WF{RigidTransform::Identity()};  ///< The flange in the world.
  std::vector<Eigen::Vector2d> uv;                  ///< Stripe samples (column, row), px.
};

/// Which intrinsics the calibration refines besides the poses and the plane.
enum class SheetOfLightIntrinsics {
  kFixed,    ///< None: the start's are kept (e.g. the chessboard's).
  kFocal,    ///< fx and fy: the image-to-laser-plane homography fixes two intrinsics (Zhang 2000).
  kFocalK1,  ///< fx, fy and k1 (cx, cy with fx, fy are not observable: docs/calibration.md).
};
/// Names: fixed, focal, focal_k1.
const EnumNames<SheetOfLightIntrinsics>& SheetOfLightIntrinsicsNames();

/// Settings of the estimation.
struct SheetOfLightParams {
  SheetOfLightIntrinsics intrinsics{SheetOfLightIntrinsics::kFixed};  ///< What else is refined.
  double outlier_mm{0.05};  ///< Samples further from the surface at an assignment are left out...
  double start_outlier_mm{2.0};  ///< ...from this gate at the first round, halved each round.
  double edge_mm{0.3};           ///< Samples this close to a face's edge are left out (ambiguous).
  int rounds{12};                ///< Face assignments (ICP rounds) at most.
  int max_evaluations{20000};    ///< Residual evaluations per round (MINPACK's maxfev).
  size_t min_samples{300};       ///< Fewer assigned samples than this are refused.
};

/// The unknowns: the starting point going in, the estimate coming out.
struct SheetOfLightState {
  std::vector<CameraModel> cameras;             ///< Intrinsics and distortion (X_PC ignored).
  std::vector<RigidTransform> X_FC;             ///< Each camera in the flange.
  Plane plane_C0{Eigen::Vector3d::UnitY(), 0};  ///< The laser plane in camera 0.
};

/// What the calibration found.
struct SheetOfLightResult {
  SheetOfLightState estimate;
  double rms_mm{0};                   ///< RMS distance of the used samples from the surface.
  std::vector<double> camera_rms_mm;  ///< The same per camera.
  size_t samples{0};                  ///< Samples used in the last round.
  size_t offered{0};                  ///< Samples given.
  int rounds{0};                      ///< Rounds of assignment and refinement run.
};

/// The point where the ray of pixel `uv` of camera `k` meets the laser plane, in the world, for
/// `state` and flange pose X_WF; false when the ray misses the plane (parallel or behind).
bool TriangulateSample(const SheetOfLightState& state,
                       int k,
                       const RigidTransform& X_WF,
                       const Eigen::Vector2d& uv,
                       Eigen::Vector3d* p_W);

/// Point-to-surface registration of the stripe samples with the known target: samples are
/// triangulated with the current state, each assigned to the nearest face of `triangles_W`
/// (Chen and Medioni 1992, "Object modelling by registration of multiple range images", IVC 10,
/// point-to-plane), and the state refined by MINPACK's Levenberg-Marquardt (Moré 1978, through
/// Eigen's unsupported LevenbergMarquardt, central differences) on the signed distances; repeated
/// until the assignment stops changing. Throws Error at `source` for too few samples on the
/// target or a degenerate (singular) problem.
SheetOfLightResult CalibrateSheetOfLight(
    const std::vector<SheetOfLightProfile>& profiles,
    const std::vector<std::array<Eigen::Vector3d, 3>>& triangles_W,
    const SheetOfLightState& start,
    const SheetOfLightParams& params,
    const std::string& source);

}  // namespace povscan::calib
