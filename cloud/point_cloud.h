#pragma once
// The reconstructed point cloud: world-frame points with where each came from.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace povscan::cloud {

/// One reconstructed point.
struct CloudPoint {
  Eigen::Vector3d p_W;  ///< Position in the robot base / world frame, mm.
  uint32_t frame{0};    ///< Laser frame index.
  uint8_t camera{0};    ///< Camera index in the probe.
  uint16_t column{0};   ///< Sensor column u the stripe sample came from.
  float row{0};         ///< Subpixel sensor row v of the stripe sample.
  float intensity{0};   ///< Stripe peak intensity, full scale 1.
  /// Unit vector from the point towards the optical centre of the camera that saw it (world
  /// frame): the normal orientation Poisson meshing needs (cloud.ply's nx, ny, nz).
  Eigen::Vector3f view_W{Eigen::Vector3f::Zero()};
};

/// A point cloud.
using PointCloud = std::vector<CloudPoint>;

}  // namespace povscan::cloud
