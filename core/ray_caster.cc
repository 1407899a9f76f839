#include "core/ray_caster.h"

#include <embree3/rtcore.h>

#include <cmath>

#include "core/error.h"

namespace povscan {
namespace {

using Eigen::Vector3d;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Candidate {
  double t{kInf};
  Vector3d n{0, 0, 1};
};

void Consider(double t, const Vector3d& n, double t_min, Candidate* best) {
  if (t > t_min && t < best->t) {
    best->t = t;
    best->n = n;
  }
}

void HitBox(
    const BoxSolid& b, const Vector3d& o, const Vector3d& d, double t_min, Candidate* best) {
  // Slab method: every face plane crossing that lies within the box's other extents.
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0) continue;
    for (int side = 0; side < 2; ++side) {
      const double plane = side ? b.max[axis] : b.min[axis];
      const double t = (plane - o[axis]) / d[axis];
      if (!(t > t_min && t < best->t)) continue;
      const Vector3d p = o + t * d;
      bool inside = true;
      for (int k = 0; k < 3 && inside; ++k) {
        if (k == axis) continue;
        inside = p[k] >= b.min[k] && p[k] <= b.max[k];
      }
      if (!inside) continue;
      Vector3d n = Vector3d::Zero();
      n[axis] = side ? 1 : -1;
      Consider(t, n, t_min, best);
    }
  }
}

void HitSphere(
    const SphereSolid& s, const Vector3d& o, const Vector3d& d, double t_min, Candidate* best) {
  const Vector3d oc = o - s.center;
  const double b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0) return;
  const double sq = std::sqrt(disc);
  // Numerically stable roots.
  const double q = b > 0 ? -b - sq : -b + sq;
  double t0 = q, t1 = c / q;
  if (q == 0) t0 = t1 = 0;
  if (t0 > t1) std::swap(t0, t1);
  for (double t : {t0, t1}) Consider(t, (o + t * d - s.center) / s.radius, t_min, best);
}

void HitCylinder(
    const CylinderSolid& cyl, const Vector3d& o, const Vector3d& d, double t_min, Candidate* best) {
  const Vector3d axis_full = cyl.to - cyl.from;
  const double len = axis_full.norm();
  const Vector3d a = axis_full / len;
  const Vector3d oc = o - cyl.from;
  // Side: |(oc + t d) - ((oc + t d).a) a|^2 = r^2.
  const Vector3d dp = d - d.dot(a) * a, op = oc - oc.dot(a) * a;
  const double A = dp.squaredNorm(), B = op.dot(dp), C = op.squaredNorm() - cyl.radius * cyl.radius;
  if (A > 1e-300) {
    const double disc = B * B - A * C;
    if (disc >= 0) {
      const double sq = std::sqrt(disc);
      for (double t : {(-B - sq) / A, (-B + sq) / A}) {
        const double h = (oc + t * d).dot(a);
        if (h >= 0 && h <= len) {
          const Vector3d radial = (oc + t * d) - h * a;
          Consider(t, radial / cyl.radius, t_min, best);
        }
      }
    }
  }
  // Caps.
  const double da = d.dot(a);
  if (da != 0) {
    for (int cap = 0; cap < 2; ++cap) {
      const double h = cap ? len : 0;
      const double t = (h - oc.dot(a)) / da;
      const Vector3d q = oc + t * d - h * a;
      if (q.squaredNorm() <= cyl.radius * cyl.radius) Consider(t, cap ? a : -a, t_min, best);
    }
  }
}

/// The distance along o + t d to the plane of the triangle (v0, v1, v2), in double, with the
/// triangle's unit normal (left as it is for a triangle of no area); +inf if the ray runs
/// parallel to it. Embree's watertight test in float has already decided that the ray meets this
/// triangle, so its barycentrics are not tested again: in double, a ray within a float's error
/// of a shared edge can fall just outside the triangle Embree chose, by more than any fixed
/// tolerance on a small triangle (1e-4 of a 0.1 mm triangle 150 mm from the origin), and
/// refusing it would let the ray through the mesh.
double PlaneT(const Vector3d& o,
              const Vector3d& d,
              const Vector3d& v0,
              const Vector3d& v1,
              const Vector3d& v2,
              Vector3d* normal) {
  const Vector3d n = (v1 - v0).cross(v2 - v0);
  const double norm = n.norm();
  if (norm > 0) *normal = n / norm;
  const double dn = d.dot(n);
  if (std::abs(dn) <= 1e-12 * norm) return kInf;
  return (v0 - o).dot(n) / dn;
}

/// Whether the double distance `t` agrees with Embree's float one, `t_float`, from `o`: within
/// 10 um and the float's error of the origin and the distance. A ray that runs within about
/// 1e-6 rad of the triangle's plane meets that plane far from where Embree met the triangle (the
/// float error over the sine of the angle), maybe off the triangle; Embree's distance is then kept.
bool Agrees(double t, double t_float, const Vector3d& o) {
  return std::abs(t - t_float) <= 0.01 + 1e-6 * (o.cwiseAbs().maxCoeff() + std::abs(t_float));
}

/// One Embree ray query from o along d over [t_near, t_far].
RTCRayHit EmbreeIntersect(
    RTCScene scene, const Vector3d& o, const Vector3d& d, float t_near, float t_far) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = float(o.x());
  rh.ray.org_y = float(o.y());
  rh.ray.org_z = float(o.z());
  rh.ray.dir_x = float(d.x());
  rh.ray.dir_y = float(d.y());
  rh.ray.dir_z = float(d.z());
  rh.ray.tnear = t_near;
  rh.ray.tfar = t_far;
  rh.ray.mask = 0xFFFFFFFF;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  return rh;
}

}  // namespace

struct RayCaster::Impl {
  Workpiece workpiece;
  RTCDevice device{nullptr};
  RTCScene scene{nullptr};
  std::vector<int> geom_to_part;  // Embree geometry id -> part index
  bool has_meshes{false};

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayCaster::RayCaster(const Workpiece& workpiece) : impl_(std::make_unique<Impl>()) {
  impl_->workpiece = workpiece;
  for (size_t i = 0; i < workpiece.parts.size(); ++i) {
    if (!std::holds_alternative<MeshSolid>(workpiece.parts[i])) continue;
    if (!impl_->device) {
      impl_->device = rtcNewDevice("threads=1");
      POVSCAN_THROW_UNLESS(impl_->device != nullptr, "embree", "rtcNewDevice failed");
      impl_->scene = rtcNewScene(impl_->device);
      rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
      // Watertight: a ray through a shared edge of two triangles hits one of them.
      rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
    }
    const MeshSolid& mesh = std::get<MeshSolid>(workpiece.parts[i]);
    // Embree's BVH asserts on coordinates far beyond any part (found by the stl fuzz target).
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
      POVSCAN_THROW_UNLESS(mesh.vertices[v].cwiseAbs().maxCoeff() <= kWorldLimitMm,
                           Str("part ", i, " vertex ", v),
                           "coordinate beyond the +-",
                           kWorldLimitMm,
                           " mm world (core/scene.h)");
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
    for (size_t v = 0; v < mesh.vertices.size(); ++v)
      for (int k = 0; k < 3; ++k) vb[3 * v + k] = static_cast<float>(mesh.vertices[v][k]);
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g,
                                                              RTC_BUFFER_TYPE_INDEX,
                                                              0,
                                                              RTC_FORMAT_UINT3,
                                                              3 * sizeof(unsigned),
                                                              mesh.triangles.size()));
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) ib[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(impl_->scene, g);
    rtcReleaseGeometry(g);
    if (impl_->geom_to_part.size() <= id) impl_->geom_to_part.resize(id + 1, -1);
    impl_->geom_to_part[id] = static_cast<int>(i);
    impl_->has_meshes = true;
  }
  if (impl_->scene) rtcCommitScene(impl_->scene);
}

RayCaster::~RayCaster() = default;

std::optional<RayHit> RayCaster::Cast(const Vector3d& o,
                                      const Vector3d& d,
                                      double t_min,
                                      double t_max) const {
  Candidate best;
  best.t = t_max;
  int best_part = -1;
  const auto& parts = impl_->workpiece.parts;
  for (size_t i = 0; i < parts.size(); ++i) {
    const double before = best.t;
    std::visit(
        [&](const auto& p) {
          using T = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<T, BoxSolid>) HitBox(p, o, d, t_min, &best);
          if constexpr (std::is_same_v<T, SphereSolid>) HitSphere(p, o, d, t_min, &best);
          if constexpr (std::is_same_v<T, CylinderSolid>) HitCylinder(p, o, d, t_min, &best);
        },
        parts[i]);
    if (best.t < before) best_part = static_cast<int>(i);
  }
  if (impl_->has_meshes) {
    // Embree works in float: query a slightly wider interval, then refine in double.
    const double slack = 1e-4 * (1 + std::abs(t_min));
    float t_near = float(std::max(0.0, t_min - slack));
    // The float query may return a triangle the double refinement puts at or before t_min; then
    // look again just past it.
    for (int attempt = 0; attempt < 8; ++attempt) {
      const RTCRayHit rh = EmbreeIntersect(
          impl_->scene,
          o,
          d,
          t_near,
          std::isfinite(best.t) ? float(best.t + slack) : std::numeric_limits<float>::infinity());
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
      const int part = impl_->geom_to_part[rh.hit.geomID];
      const MeshSolid& mesh = std::get<MeshSolid>(parts[part]);
      const Eigen::Vector3i tri = mesh.triangles[rh.hit.primID];
      Vector3d n = Vector3d::Zero();
      double t =
          PlaneT(o, d, mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]], &n);
      if (!Agrees(t, rh.ray.tfar, o)) t = rh.ray.tfar;
      if (n.isZero()) {  // no area in double: Embree's float normal, or else facing the ray
        n = Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
        n = n.squaredNorm() > 0 ? Vector3d(n.normalized()) : Vector3d(-d);
      }
      if (t > t_min && t < best.t) {
        best.t = t;
        best.n = n.dot(d) > 0 ? Vector3d(-n) : n;  // face the ray
        best_part = part;
        break;
      }
      if (t > t_min) break;  // refined beyond an analytic hit already found
      t_near = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity());
    }
  }
  if (best_part < 0 || !std::isfinite(best.t)) return std::nullopt;
  RayHit hit;
  hit.t = best.t;
  hit.p_W = o + best.t * d;
  hit.n_W = best.n;
  hit.part = best_part;
  return hit;
}

bool RayCaster::Inside(const Vector3d& p) const {
  for (const Solid& s : impl_->workpiece.parts) {
    const bool in = std::visit(
        [&](const auto& q) {
          using T = std::decay_t<decltype(q)>;
          if constexpr (std::is_same_v<T, BoxSolid>) {
            return (p.array() > q.min.array()).all() && (p.array() < q.max.array()).all();
          } else if constexpr (std::is_same_v<T, SphereSolid>) {
            return (p - q.center).squaredNorm() < q.radius * q.radius;
          } else if constexpr (std::is_same_v<T, CylinderSolid>) {
            const Vector3d axis = q.to - q.from;
            const double len = axis.norm(), h = (p - q.from).dot(axis / len);
            return h > 0 && h < len &&
                   ((p - q.from) - h * axis / len).squaredNorm() < q.radius * q.radius;
          } else {
            return false;  // meshes below
          }
        },
        s);
    if (in) return true;
  }
  if (!impl_->has_meshes) return false;
  // Parity of crossings along a fixed, non-axis-aligned direction, per mesh.
  const Vector3d d = Vector3d(0.5773, 0.5821, 0.5727).normalized();
  std::vector<int> crossings(impl_->geom_to_part.size(), 0);
  float t_near = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    const RTCRayHit rh =
        EmbreeIntersect(impl_->scene, p, d, t_near, std::numeric_limits<float>::infinity());
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) break;
    ++crossings[rh.hit.geomID];
    t_near = std::nextafter(rh.ray.tfar, std::numeric_limits<float>::infinity()) + 1e-5f;
  }
  for (int c : crossings)
    if (c % 2 == 1) return true;
  return false;
}

bool RayCaster::SegmentClear(const Vector3d& a, const Vector3d& b, double eps) const {
  const double len = (b - a).norm();
  if (len <= 2 * eps) return true;
  const Vector3d d = (b - a) / len;
  return !Cast(a, d, eps, len - eps).has_value();
}

}  // namespace povscan
