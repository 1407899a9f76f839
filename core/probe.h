#pragma once
// The laser-triangulation probe: a laser sheet from origin O and two pinhole cameras, one on each
// side of the sheet. Probe frame P: origin at the laser origin O, +z along the laser's central ray
// (towards the part), +x along the laser line, laser plane = { y_P = 0 }. Cameras follow OpenCV's
// pinhole convention: x right, y down, z forward; pixel (0, 0) is the centre of the first pixel.

#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan {

/// OpenCV's lens distortion (Brown-Conrady, the first five coefficients of cv::calibrateCamera):
/// a normalised point (x, y), r^2 = x^2 + y^2, moves to
///   x_d = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2),
///   y_d = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y.
struct LensDistortion {
  double k1{0}, k2{0}, p1{0}, p2{0}, k3{0};  ///< OpenCV's order; all zero: a pinhole.
  /// True if any coefficient is non-zero.
  bool Any() const { return k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0 || k3 != 0; }
  /// The distorted normalised point of the undistorted normalised point `xy`.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xy) const;
  /// The inverse of Distort by Newton's method on the exact Jacobian, to machine precision
  /// (OpenCV's cv::undistortPoints iterates a fixed-point rule a few times and stops short of it).
  /// Returns false if it does not converge (the map folds over there).
  bool Undistort(const Eigen::Vector2d& xy_d, Eigen::Vector2d* xy) const;
  /// The 2x2 Jacobian of Distort at `xy`.
  Eigen::Matrix2d Jacobian(const Eigen::Vector2d& xy) const;
  /// The coefficients as OpenCV's (k1, k2, p1, p2, k3) vector.
  std::array<double, 5> Coefficients() const { return {k1, k2, p1, p2, k3}; }
};

/// A pinhole camera with OpenCV's lens distortion and its pose in the probe frame.
struct CameraModel {
  std::string name;             ///< "left"/"right" etc., used in file names.
  int width{480};               ///< Pixels along the laser line (sensor columns).
  int height{640};              ///< Pixels across the line (sensor rows, the depth direction).
  double fx{1000}, fy{1000};    ///< Focal lengths, px.
  double cx{239.5}, cy{319.5};  ///< Principal point, px (OpenCV convention).
  LensDistortion distortion;    ///< Lens distortion (default none: today's pinhole).
  RigidTransform X_PC{RigidTransform::Identity()};  ///< Camera pose in the probe frame.

  /// The OpenCV camera matrix K.
  Eigen::Matrix3d K() const;
  /// Projects p_CQ (camera frame) to pixel coordinates with the distortion, as cv::projectPoints
  /// does; requires z > 0.
  Eigen::Vector2d ProjectCamera(const Eigen::Vector3d& p_CQ) const;
  /// Projects p_PQ (probe frame) to pixel coordinates.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_PQ) const;
  /// The unit direction, in the camera frame, of the ray through pixel (u, v): the pixel is
  /// undistorted exactly (LensDistortion::Undistort). NaN if the undistortion does not converge.
  Eigen::Vector3d RayCamera(double u, double v) const;
};

/// The laser sheet.
struct LaserModel {
  double fan_half_angle_deg{15};      ///< Half opening of the fan in the laser plane.
  double stripe_sigma_mm{0.2};        ///< Gaussian sigma of the sheet's thickness profile.
  double peak_irradiance{0.9};        ///< Irradiance on a normal surface at reference_distance_mm.
  double reference_distance_mm{150};  ///< Distance at which peak_irradiance applies (falls as 1/r).
};

/// Readout timing of the CMOS sensor: frame time = fixed + rows * per_row, capped at max_fps.
struct SensorTiming {
  double fixed_ms{3.3333};     ///< Exposure and overhead independent of the window.
  double per_row_us{26.0417};  ///< Readout time per sensor row in the window of interest.
  double max_fps{150};         ///< The sensor's upper frame-rate limit.
  /// The highest frame rate for a window of `rows` sensor rows.
  double MaxFrameRate(int rows) const;
};

/// The figures a probe is designed to: the paper's, by default.
struct ProbeDesign {
  double near_mm{71};        ///< Start of the measuring range, from O along +z_P.
  double far_mm{242};        ///< End of the measuring range.
  double width_near_mm{31};  ///< Scan-line width at near_mm.
  double width_far_mm{83};   ///< Scan-line width at far_mm.
  int line_samples{480};     ///< Sensor columns: samples along the laser line.
  int depth_pixels{640};     ///< Sensor rows: the measuring range fills them.
};

/// The whole probe.
struct Probe {
  std::string id;      ///< The probe file's `id` (a serial number); empty: see ProbeIdentity.
  double near_mm{71};  ///< Measuring range, from O along +z_P.
  double far_mm{242};
  LaserModel laser;                  ///< The laser sheet.
  SensorTiming timing;               ///< Sensor readout timing.
  std::vector<CameraModel> cameras;  ///< Both cameras (index = camera id in clouds and files).
  RigidTransform X_FP{RigidTransform::Identity()};  ///< Tool transform: probe in robot flange.
  /// The laser plane in P, n . p + d = 0: y_P = 0 for a designed probe; a calibrated probe
  /// (calib/ ProbeFromCalibration) carries its estimate expressed in the true P.
  Eigen::Hyperplane<double, 3> laser_plane_P{Eigen::Vector3d::UnitY(), 0.0};

  /// Intersects camera `cam`'s ray through pixel (u, v) with the laser plane; false if parallel or
  /// behind the camera. Writes the point in the probe frame.
  bool PixelToLaserPlane(int cam, double u, double v, Eigen::Vector3d* p_PQ) const;
  /// The rows [first, last] of camera `cam` that laser-plane points at depths [z0, z1] can reach,
  /// widened by `margin_px` and clamped to the sensor.
  std::array<int, 2> RowWindow(int cam, double z0, double z1, double margin_px) const;
};

/// Field-of-view figures of one camera in the laser plane, from its sensor corners.
struct FieldOfView {
  double near_mm, far_mm;                ///< Depth of the sensor's top and bottom edges, along z_P.
  double width_near_mm, width_far_mm;    ///< Line width at those depths.
  Eigen::Vector3d apex_P;                ///< O': where the trapezoid's sides meet (probe frame).
  double mm_per_px_near, mm_per_px_far;  ///< Depth resolution along z_P at near / far range.
};

/// Projects camera `cam`'s sensor corners onto the laser plane and measures the trapezoid.
FieldOfView ComputeFieldOfView(const Probe& probe, int cam);

/// The scan-line width of camera 0's field of view at `depth_mm` from O (linear in depth).
double LineWidthAt(const Probe& probe, double depth_mm);

/// Places two cameras symmetrically about the laser plane so that `design`'s range exactly fills
/// the sensor rows and its widths fill the columns, with the principal point at the sensor centre.
/// Derivation: docs/probe_design.md.
Probe DesignProbe(const ProbeDesign& design, const LaserModel& laser, const SensorTiming& timing);

/// The identity a calibration file names its probe by: `id` when the probe file gives one, else a
/// hash of everything that makes the probe what it is (design, laser, distortion, tool).
std::string ProbeIdentity(const Probe& probe);

/// Refuses a distortion that folds over inside camera `camera`'s sensor (its map must stay
/// one-to-one there, or no ray is defined): throws Error at `source`.
void CheckDistortion(const CameraModel& camera, const std::string& source);

/// Loads a probe file (see examples/probes/paper_probe.yaml). `distortion:` is one map of k1, k2,
/// p1, p2, k3 for both cameras, or a list with one map per camera.
Probe LoadProbe(const YamlNode& node);

}  // namespace povscan
