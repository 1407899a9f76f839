#include "cloud/ghost_truth.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.h"

namespace povscan::cloud {

using Eigen::Vector3d;

namespace {

// What pixel (u, v) sees after one mirror bounce.
struct BounceSample {
  double v{0};
  double s{0};  // signed distance of the mirrored ray's hit from the laser plane, mm
  Vector3d mirror_W, p_W, n_W;
  int mirror_part{-1}, lit_part{-1};
  double reflection{0};
};

// The plane n . p + d = 0 of P (unit n) in W.
Eigen::Hyperplane<double, 3> PlaneInWorld(const Eigen::Hyperplane<double, 3>& plane_P,
                                          const RigidTransform& X_WP) {
  const Vector3d n_W = X_WP.linear() * plane_P.normal();
  return Eigen::Hyperplane<double, 3>(n_W, X_WP * (-plane_P.offset() * plane_P.normal()));
}

class GhostTracer {
 public:
  GhostTracer(const Probe& probe,
              int cam,
              const RigidTransform& X_WP,
              const Workpiece& workpiece,
              const RayCaster& truth)
      : probe_(probe),
        cam_(probe.cameras.at(cam)),
        X_WC_(X_WP * cam_.X_PC),
        X_PW_(X_WP.inverse()),
        O_W_(X_WP.translation()),
        plane_W_(PlaneInWorld(probe.laser_plane_P, X_WP)),
        tan_fan_(std::tan(DegToRad(probe.laser.fan_half_angle_deg))),
        workpiece_(workpiece),
        truth_(truth) {}

  // The camera ray of (u, v) mirrored once; nullopt where it meets no mirror or nothing after it.
  std::optional<BounceSample> Sample(int u, double v) const {
    const Vector3d d_C = cam_.RayCamera(u, v);
    if (!d_C.allFinite()) return std::nullopt;
    const Vector3d d = (X_WC_.linear() * d_C).normalized();
    const auto mirror = truth_.Cast(X_WC_.translation(), d);
    if (!mirror) return std::nullopt;
    const double reflection = workpiece_.PartMaterial(static_cast<size_t>(mirror->part)).reflection;
    if (reflection <= 0) return std::nullopt;
    const Vector3d r = d - 2 * d.dot(mirror->n_W) * mirror->n_W;
    const auto lit = truth_.Cast(mirror->p_W, r, 1e-4);
    if (!lit) return std::nullopt;
    BounceSample b;
    b.v = v;
    b.s = plane_W_.signedDistance(lit->p_W);
    b.mirror_W = mirror->p_W;
    b.p_W = lit->p_W;
    b.n_W = lit->n_W;
    b.mirror_part = mirror->part;
    b.lit_part = lit->part;
    b.reflection = reflection;
    return b;
  }

  // The crossing of the laser plane between samples a and b (same parts, opposite signs), by
  // bisection on the row; nullopt if the surfaces between them are not one continuous face.
  std::optional<BounceSample> Bisect(int u, BounceSample a, BounceSample b) const {
    for (int it = 0; it < 44; ++it) {  // 1 px / 2^44: below a double's step at rows of 1000s
      const auto m = Sample(u, 0.5 * (a.v + b.v));
      if (!m || m->mirror_part != a.mirror_part || m->lit_part != a.lit_part) return std::nullopt;
      if ((m->s < 0) == (a.s < 0))
        a = *m;
      else
        b = *m;
    }
    const BounceSample& c = std::abs(a.s) < std::abs(b.s) ? a : b;
    if (std::abs(c.s) > 1e-6) return std::nullopt;
    return c;
  }

  // The ghost of crossing c if the sheet lights its point: inside the fan, facing O, in sight.
  std::optional<GhostCrossing> Lit(const BounceSample& c) const {
    const Vector3d p_P = X_PW_ * c.p_W;
    if (p_P.z() <= 0 || std::abs(p_P.x()) > p_P.z() * tan_fan_) return std::nullopt;
    const Vector3d to_laser = O_W_ - c.p_W;
    const double cos_inc = to_laser.normalized().dot(c.n_W);
    if (cos_inc <= 0 || !truth_.SegmentClear(O_W_, c.p_W, 1e-4)) return std::nullopt;
    GhostCrossing g;
    g.v = c.v;
    g.p_W = c.p_W;
    g.mirror_W = c.mirror_W;
    g.mirror_part = c.mirror_part;
    g.strength = c.reflection * cos_inc * probe_.laser.reference_distance_mm / to_laser.norm();
    return g;
  }

 private:
  const Probe& probe_;
  const CameraModel& cam_;
  RigidTransform X_WC_, X_PW_;
  Vector3d O_W_;
  Eigen::Hyperplane<double, 3> plane_W_;
  double tan_fan_;
  const Workpiece& workpiece_;
  const RayCaster& truth_;
};

}  // namespace

std::vector<std::vector<GhostCrossing>> ExpectedGhosts(const Probe& probe,
                                                       int cam,
                                                       const RigidTransform& X_WP,
                                                       const Workpiece& workpiece,
                                                       const RayCaster& truth,
                                                       int first_row,
                                                       int last_row,
                                                       double row_step_px) {
  const CameraModel& camera = probe.cameras.at(cam);
  std::vector<std::vector<GhostCrossing>> out(camera.width);
  POVSCAN_THROW_UNLESS(row_step_px > 0 && row_step_px <= 16,
                       "ExpectedGhosts",
                       "row_step_px must lie in (0, 16], not ",
                       row_step_px);
  if (!workpiece.Reflects()) return out;
  last_row = last_row < 0 ? camera.height - 1 : last_row;
  const GhostTracer tracer(probe, cam, X_WP, workpiece, truth);
  const double v0 = first_row - 0.5, v1 = last_row + 0.5;
  const int n = static_cast<int>(std::ceil((v1 - v0) / row_step_px));
  for (int u = 0; u < camera.width; ++u) {
    std::optional<BounceSample> prev;
    for (int i = 0; i <= n; ++i) {
      const auto cur = tracer.Sample(u, std::min(v1, v0 + i * row_step_px));
      if (prev && cur && prev->mirror_part == cur->mirror_part && prev->lit_part == cur->lit_part &&
          (prev->s < 0) != (cur->s < 0))
        if (const auto c = tracer.Bisect(u, *prev, *cur))
          if (const auto g = tracer.Lit(*c)) out[u].push_back(*g);
      prev = cur;
    }
  }
  return out;
}

}  // namespace povscan::cloud
