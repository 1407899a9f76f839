#pragma once
// Exact ray casting of the true workpiece geometry, the source of every ground truth in povscan.
// Boxes, spheres and cylinders are intersected analytically in double precision; meshes go
// through Embree's watertight BVH in float, and the ray is re-intersected in double with the
// plane of the triangle Embree found (so no ray slips through a shared edge).

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>

#include "core/scene.h"

namespace povscan {

/// The first surface point a ray meets.
struct RayHit {
  double t{0};          ///< Distance along the (unit) ray direction, mm.
  Eigen::Vector3d p_W;  ///< The hit point, world frame.
  Eigen::Vector3d n_W;  ///< Unit outward surface normal at the hit.
  int part{-1};         ///< Index into Workpiece::parts.
};

/// Casts rays against a Workpiece. Thread-safe for concurrent queries after construction.
class RayCaster {
 public:
  /// Builds acceleration structures for the workpiece (kept by reference semantics: copied).
  explicit RayCaster(const Workpiece& workpiece);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// The first hit with t in (t_min, t_max) along origin + t * dir; `dir` must be unit length.
  std::optional<RayHit> Cast(const Eigen::Vector3d& origin,
                             const Eigen::Vector3d& dir,
                             double t_min = 0,
                             double t_max = std::numeric_limits<double>::infinity()) const;

  /// True if `p` lies strictly inside some solid of the union (meshes: by ray-crossing parity).
  bool Inside(const Eigen::Vector3d& p) const;

  /// True if the open segment from a to b, shortened by `eps` mm at both ends, hits nothing.
  bool SegmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double eps = 1e-6) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace povscan
