#include "cloud/view_error.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace povscan::cloud
