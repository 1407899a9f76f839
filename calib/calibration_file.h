#pragma once
// A probe calibration and its file: OpenCV FileStorage YAML, readable unchanged by
// cv2.FileStorage. Layout (docs/calibration.md), all lengths mm:
//   schema: "povscan.probe_calibration"   schema_version: 1   probe_id: "<ProbeIdentity>"
//   cameras: [ { name, image_width, image_height, K (3x3), distortion (1x5: k1 k2 p1 p2 k3),
//                T_probe_camera (4x4: X_PC, camera pose in the probe frame),
//                reprojection_rms_px } ... ]
//   laser_plane: 1x4 (a, b, c, d) with a x + b y + c z + d = 0 in the probe frame (y = 0 here)
//   T_flange_probe: 4x4 (X_FP, the tool transform)
// The dataset exporter writes the same layout through WriteCalibration.

#include <filesystem>
#include <string>
#include <vector>

#include "core/probe.h"

namespace povscan::calib {

/// The file's schema name and the version this build reads and writes.
inline constexpr const char* kCalibrationSchema = "povscan.probe_calibration";
inline constexpr int kCalibrationSchemaVersion = 1;

/// One camera of a probe calibration.
struct CameraCalibration {
  std::string name;
  int width{0}, height{0};
  Eigen::Matrix3d K{Eigen::Matrix3d::Identity()};
  LensDistortion distortion;
  RigidTransform X_PC{RigidTransform::Identity()};  ///< Camera in the (calibrated) probe frame.
  double reprojection_rms_px{0};
};

/// Everything a probe calibration says.
struct ProbeCalibration {
  std::string probe_id;                    ///< ProbeIdentity of the probe it belongs to.
  std::vector<CameraCalibration> cameras;  ///< Same order as the probe's cameras.
  Eigen::Hyperplane<double, 3> laser_plane_P{Eigen::Vector3d::UnitY(), 0.0};  ///< In P.
  RigidTransform X_FP{RigidTransform::Identity()};  ///< The tool transform.
};

/// Writes `cal` to `file` (cv::FileStorage YAML). Throws Error if it cannot.
void WriteCalibration(const ProbeCalibration& cal, const std::filesystem::path& file);

/// Reads a calibration file. Throws Error naming the file and key for a file that is not one, of
/// another schema or version, or with a missing or malformed entry.
ProbeCalibration ReadCalibration(const std::filesystem::path& file);

/// The probe to triangulate with: `truth` (range, laser, timing) with the calibration's cameras
/// and laser plane. Frame poses in povscan are the true probe poses X_WP (the flange's pose
/// through the true tool), so the calibrated cameras and plane are expressed in the true P:
/// X_PC = X_FP^-1 * X_FP^cal * X_PC^cal. Throws Error at `source` if the calibration names
/// another probe (ProbeIdentity) or another number or size of cameras.
Probe ProbeFromCalibration(const Probe& truth,
                           const ProbeCalibration& cal,
                           const std::string& source);

}  // namespace povscan::calib
