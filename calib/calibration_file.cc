#include "calib/calibration_file.h"

#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>

#include "core/error.h"
#include "core/system_reason.h"

namespace povscan::calib {

namespace {

cv::Mat Mat4(const RigidTransform& X) {
  cv::Mat m;
  cv::eigen2cv(Eigen::Matrix4d(X.matrix()), m);
  return m;
}

// Reads a matrix entry of exactly rows x cols doubles.
cv::Mat Need(const cv::FileNode& parent,
             const std::string& key,
             int rows,
             int cols,
             const std::string& where) {
  const cv::FileNode n = parent[key];
  POVSCAN_THROW_UNLESS(!n.empty(), where, "missing '", key, "'");
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception&) {
    throw Error(where, Str("'", key, "' is not a matrix"));
  }
  POVSCAN_THROW_UNLESS(m.rows == rows && m.cols == cols,
                       where,
                       "'",
                       key,
                       "' must be ",
                       rows,
                       "x",
                       cols,
                       ", got ",
                       m.rows,
                       "x",
                       m.cols);
  m.convertTo(m, CV_64F);
  return m;
}

RigidTransform Rigid(const cv::Mat& m, const std::string& where, const std::string& key) {
  Eigen::Matrix4d e;
  cv::cv2eigen(m, e);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = e.topLeftCorner<3, 3>();
  X.translation() = e.topRightCorner<3, 1>();
  const double err = (X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm();
  POVSCAN_THROW_UNLESS(err < 1e-6 && X.linear().determinant() > 0,
                       where,
                       "'",
                       key,
                       "' is not a rigid transform (its rotation part is off by ",
                       err,
                       ")");
  return X;
}

}  // namespace

void WriteCalibration(const ProbeCalibration& cal, const std::filesystem::path& file) {
  cv::FileStorage fs;
  try {
    fs.open(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw Error(file.string(), Str("cannot write the calibration: ", e.what()));
  }
  POVSCAN_THROW_UNLESS(fs.isOpened(), file.string(), "cannot write the calibration");
  fs << "schema" << kCalibrationSchema << "schema_version" << kCalibrationSchemaVersion;
  fs << "probe_id" << cal.probe_id;
  fs << "cameras"
     << "[";
  for (const auto& c : cal.cameras) {
    cv::Mat K, d(1, 5, CV_64F);
    cv::eigen2cv(c.K, K);
    for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion.Coefficients()[i];
    fs << "{"
       << "name" << c.name << "image_width" << c.width << "image_height" << c.height << "K" << K
       << "distortion" << d << "T_probe_camera" << Mat4(c.X_PC) << "reprojection_rms_px"
       << c.reprojection_rms_px << "}";
  }
  fs << "]";
  const cv::Mat plane = (cv::Mat_<double>(1, 4) << cal.laser_plane_P.normal().x(),
                         cal.laser_plane_P.normal().y(),
                         cal.laser_plane_P.normal().z(),
                         cal.laser_plane_P.offset());
  fs << "laser_plane" << plane << "T_flange_probe" << Mat4(cal.X_FP);
  fs.release();
}

ProbeCalibration ReadCalibration(const std::filesystem::path& file) {
  const std::string f = file.string();
  std::error_code ec;
  POVSCAN_THROW_UNLESS(
      std::filesystem::exists(file, ec), f, "no such calibration file", SystemReason(ec));
  cv::FileStorage fs;
  try {
    fs.open(f, cv::FileStorage::READ);
  } catch (const cv::Exception&) {
    throw Error(f, "not an OpenCV FileStorage file (YAML, XML or JSON)");
  }
  POVSCAN_THROW_UNLESS(fs.isOpened(), f, "not an OpenCV FileStorage file (YAML, XML or JSON)");
  const cv::FileNode root = fs.root();
  std::string schema;
  if (!root["schema"].empty() && root["schema"].isString()) root["schema"] >> schema;
  POVSCAN_THROW_UNLESS(schema == kCalibrationSchema,
                       f + " key 'schema'",
                       "not a povscan probe calibration (schema '",
                       schema,
                       "', expected '",
                       kCalibrationSchema,
                       "')");
  int version = -1;
  if (!root["schema_version"].empty() && root["schema_version"].isInt())
    root["schema_version"] >> version;
  POVSCAN_THROW_UNLESS(version == kCalibrationSchemaVersion,
                       f + " key 'schema_version'",
                       "schema version ",
                       version,
                       " is not the one this povscan reads (",
                       kCalibrationSchemaVersion,
                       ")");
  ProbeCalibration cal;
  POVSCAN_THROW_UNLESS(root["probe_id"].isString(), f + " key 'probe_id'", "missing probe_id");
  root["probe_id"] >> cal.probe_id;
  const cv::FileNode cams = root["cameras"];
  POVSCAN_THROW_UNLESS(cams.isSeq() && cams.size() > 0, f + " key 'cameras'", "no cameras");
  for (size_t i = 0; i < cams.size(); ++i) {
    const cv::FileNode n = cams[static_cast<int>(i)];
    const std::string where = Str(f, " key 'cameras[", i, "]'");
    CameraCalibration c;
    n["name"] >> c.name;
    n["image_width"] >> c.width;
    n["image_height"] >> c.height;
    POVSCAN_THROW_UNLESS(c.width > 0 && c.height > 0, where, "missing or bad image size");
    cv::cv2eigen(Need(n, "K", 3, 3, where), c.K);
    const cv::Mat d = Need(n, "distortion", 1, 5, where);
    c.distortion = {
        d.at<double>(0), d.at<double>(1), d.at<double>(2), d.at<double>(3), d.at<double>(4)};
    c.X_PC = Rigid(Need(n, "T_probe_camera", 4, 4, where), where, "T_probe_camera");
    if (!n["reprojection_rms_px"].empty()) n["reprojection_rms_px"] >> c.reprojection_rms_px;
    cal.cameras.push_back(c);
  }
  const cv::Mat plane = Need(root, "laser_plane", 1, 4, f);
  const Eigen::Vector3d n(plane.at<double>(0), plane.at<double>(1), plane.at<double>(2));
  POVSCAN_THROW_UNLESS(std::abs(n.norm() - 1) < 1e-6,
                       f + " key 'laser_plane'",
                       "the plane's normal (a, b, c) must be a unit vector");
  cal.laser_plane_P = Eigen::Hyperplane<double, 3>(n, plane.at<double>(3));
  cal.X_FP = Rigid(Need(root, "T_flange_probe", 4, 4, f), f, "T_flange_probe");
  return cal;
}

Probe ProbeFromCalibration(const Probe& truth,
                           const ProbeCalibration& cal,
                           const std::string& source) {
  POVSCAN_THROW_UNLESS(cal.probe_id == ProbeIdentity(truth),
                       source,
                       "the calibration is for probe '",
                       cal.probe_id,
                       "', not for this scene's probe '",
                       ProbeIdentity(truth),
                       "'");
  POVSCAN_THROW_UNLESS(cal.cameras.size() == truth.cameras.size(),
                       source,
                       "the calibration has ",
                       cal.cameras.size(),
                       " cameras, the probe ",
                       truth.cameras.size());
  Probe p = truth;
  const RigidTransform X_PPcal = truth.X_FP.inverse() * cal.X_FP;
  for (size_t k = 0; k < cal.cameras.size(); ++k) {
    const CameraCalibration& c = cal.cameras[k];
    CameraModel& m = p.cameras[k];
    POVSCAN_THROW_UNLESS(c.width == m.width && c.height == m.height,
                         source,
                         "camera ",
                         k,
                         " is ",
                         c.width,
                         "x",
                         c.height,
                         " in the calibration but ",
                         m.width,
                         "x",
                         m.height,
                         " on the probe");
    m.fx = c.K(0, 0);
    m.fy = c.K(1, 1);
    m.cx = c.K(0, 2);
    m.cy = c.K(1, 2);
    m.distortion = c.distortion;
    m.X_PC = X_PPcal * c.X_PC;
  }
  p.laser_plane_P = cal.laser_plane_P;
  p.laser_plane_P.transform(X_PPcal.linear(), Eigen::Isometry);
  p.laser_plane_P.offset() -= p.laser_plane_P.normal().dot(X_PPcal.translation());
  return p;
}

}  // namespace povscan::calib
