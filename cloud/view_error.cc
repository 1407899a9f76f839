#include "cloud/view_error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace povscan::cloud {

double MillimetresPerRow(const Probe& probe, int cam, double u, double v) {
  Eigen::Vector3d a, b;
  if (!probe.PixelToLaserPlane(cam, u, v - 0.5, &a) ||
      !probe.PixelToLaserPlane(cam, u, v + 0.5, &b))
    return std::numeric_limits<double>::infinity();
  return (b - a).norm();
}

double ExpectedPointError(const Probe& probe,
                          const CloudPoint& q,
                          const Eigen::Vector3d& laser_origin_W,
                          const Eigen::Vector3d& normal_W) {
  const double per_row = MillimetresPerRow(probe, q.camera, q.column, q.row);
  const Eigen::Vector3d ray = (q.p_W - laser_origin_W).normalized();
  const double cos_incidence = std::max(1e-3, std::abs(ray.dot(normal_W)));
  const double peak = std::max(1e-6, static_cast<double>(q.intensity));
  return per_row / (peak * cos_incidence);
}

namespace {

// sigma_0 from the pixel's laser-plane point p and the points a, b of rows v -+ 0.5.
double FaceOn(const Probe& probe,
              int cam,
              const Eigen::Vector3d& p,
              const Eigen::Vector3d& a,
              const Eigen::Vector3d& b) {
  const Eigen::Vector3d r = (p - probe.cameras.at(cam).X_PC.translation()).normalized();
  const double along_sheet = std::abs(probe.laser_plane_P.normal().dot(r));
  const double per_row = std::abs((b - a).z()) / std::abs(r.z());  // E_0
  const double sigma = probe.laser.stripe_sigma_mm / (along_sheet * per_row);
  return std::isfinite(sigma) ? sigma : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double FaceOnStripeSigma(const Probe& probe, int cam, double u, double v) {
  Eigen::Vector3d p, a, b;
  if (!probe.PixelToLaserPlane(cam, u, v, &p) || !probe.PixelToLaserPlane(cam, u, v - 0.5, &a) ||
      !probe.PixelToLaserPlane(cam, u, v + 0.5, &b))
    return std::numeric_limits<double>::quiet_NaN();
  return FaceOn(probe, cam, p, a, b);
}

cv::Mat FaceOnStripeSigmaImage(const Probe& probe, int cam) {
  const CameraModel& c = probe.cameras.at(cam);
  cv::Mat out(c.height, c.width, CV_32FC1);
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(kNaN);
  std::vector<Eigen::Vector3d> half(c.height + 1);  // rows v - 0.5 for v = 0 .. height
  for (int u = 0; u < c.width; ++u) {
    for (int v = 0; v <= c.height; ++v)
      if (!probe.PixelToLaserPlane(cam, u, v - 0.5, &half[v])) half[v] = none;
    for (int v = 0; v < c.height; ++v) {
      Eigen::Vector3d p;
      const bool ok = probe.PixelToLaserPlane(cam, u, v, &p);
      out.at<float>(v, u) =
          static_cast<float>(ok ? FaceOn(probe, cam, p, half[v], half[v + 1]) : kNaN);
    }
  }
  return out;
}

}  // namespace povscan::cloud
