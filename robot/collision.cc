#include "robot/collision.h"

#include <fcl/fcl.h>

#include <Eigen/Geometry>
#include <cmath>

#include "core/error.h"
#include "core/ray_caster.h"

namespace povscan::robot {

using Eigen::Matrix3d;
using Eigen::Vector3d;

std::vector<Capsule> ArmCapsules(const ArmModel& arm, const Joints& q_deg) {
  const double d2r = M_PI / 180;
  const Matrix3d R1 = Eigen::AngleAxisd(q_deg[0] * d2r, Vector3d::UnitZ()).matrix();
  const Matrix3d R2 = R1 * Eigen::AngleAxisd(q_deg[1] * d2r, Vector3d::UnitY()).matrix();
  const Matrix3d R23 =
      R1 * Eigen::AngleAxisd((q_deg[1] + q_deg[2]) * d2r, Vector3d::UnitY()).matrix();
  const Vector3d top(0, 0, arm.d1);
  const Vector3d shoulder = R1 * Vector3d(arm.a1, 0, arm.d1);
  const Vector3d elbow = shoulder + R2 * Vector3d(arm.a2, 0, 0);
  const Vector3d offset = elbow + R23 * Vector3d(-arm.a3, 0, 0);
  const Vector3d wrist = offset + R23 * Vector3d(0, 0, arm.d4);
  const Vector3d flange = ForwardKinematics(arm, q_deg).translation();
  return {{"base", Vector3d::Zero(), top, 85},
          {"shoulder", top, shoulder, 70},
          {"upper_arm", shoulder, elbow, 60},
          {"elbow", elbow, offset, 55},
          {"forearm", offset, wrist, 45},
          {"wrist", wrist, flange, 40}};
}

OrientedBox ProbeHousing(const Probe& probe, double margin_mm) {
  Eigen::AlignedBox3d b(Vector3d::Zero());
  for (const auto& c : probe.cameras) b.extend(c.X_PC.translation());
  b.extend(probe.X_FP.inverse().translation());  // the flange, in P
  OrientedBox box;
  box.X.translation() = b.center();
  box.half = 0.5 * b.sizes() + Vector3d::Constant(margin_mm);
  return box;
}

struct CollisionWorld::Impl {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
  std::vector<std::string> names;
  std::unique_ptr<RayCaster> inside;  // for bodies swallowed whole by a mesh
};

namespace {

fcl::Transform3d Place(const Vector3d& centre, const Vector3d& axis) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.translation() = centre;
  if (axis.norm() > 0)
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis.normalized()).matrix();
  return X;
}

std::unique_ptr<fcl::CollisionObjectd> CapsuleObject(const Capsule& c) {
  const Vector3d axis = c.b - c.a;
  std::shared_ptr<fcl::CollisionGeometryd> g;
  if (axis.norm() < 1e-9)
    g = std::make_shared<fcl::Sphered>(c.radius);
  else
    g = std::make_shared<fcl::Capsuled>(c.radius, axis.norm());
  return std::make_unique<fcl::CollisionObjectd>(g, Place(0.5 * (c.a + c.b), axis));
}

std::string Kind(const Solid& s) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, BoxSolid>) return "box";
        if constexpr (std::is_same_v<T, SphereSolid>) return "sphere";
        if constexpr (std::is_same_v<T, CylinderSolid>) return "cylinder";
        return "mesh";
      },
      s);
}

}  // namespace

CollisionWorld::CollisionWorld(const Workpiece& w, std::vector<std::string> names)
    : impl_(std::make_unique<Impl>()) {
  for (size_t i = 0; i < w.parts.size(); ++i) {
    const Solid& s = w.parts[i];
    std::shared_ptr<fcl::CollisionGeometryd> g;
    fcl::Transform3d X = fcl::Transform3d::Identity();
    if (const auto* b = std::get_if<BoxSolid>(&s)) {
      const Vector3d size = b->max - b->min;
      g = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
      X.translation() = 0.5 * (b->min + b->max);
    } else if (const auto* sp = std::get_if<SphereSolid>(&s)) {
      g = std::make_shared<fcl::Sphered>(sp->radius);
      X.translation() = sp->center;
    } else if (const auto* c = std::get_if<CylinderSolid>(&s)) {
      const Vector3d axis = c->to - c->from;
      g = std::make_shared<fcl::Cylinderd>(c->radius, axis.norm());
      X = Place(0.5 * (c->from + c->to), axis);
    } else {
      const auto& m = std::get<MeshSolid>(s);
      auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
      std::vector<fcl::Triangle> tris;
      for (const auto& t : m.triangles) tris.emplace_back(t[0], t[1], t[2]);
      bvh->beginModel();
      bvh->addSubModel(m.vertices, tris);
      bvh->endModel();
      g = bvh;
    }
    impl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(g, X));
    impl_->names.push_back(i < names.size() && !names[i].empty()
                               ? names[i]
                               : Str("workpiece part ", i, " (", Kind(s), ")"));
  }
  impl_->inside = std::make_unique<RayCaster>(w);
}

CollisionWorld::~CollisionWorld() = default;

Clearance CollisionWorld::Query(const std::vector<Capsule>& capsules,
                                const OrientedBox& box) const {
  Clearance best;
  auto consider = [&](fcl::CollisionObjectd& body,
                      const std::string& name,
                      const std::vector<Vector3d>& points) {
    for (const Vector3d& p : points) {
      if (impl_->inside->Inside(p)) {
        best = {-1, name, "the workpiece", true};
        return;
      }
    }
    for (size_t i = 0; i < impl_->objects.size(); ++i) {
      fcl::DistanceRequestd req;
      req.enable_signed_distance = true;
      fcl::DistanceResultd res;
      fcl::distance(&body, impl_->objects[i].get(), req, res);
      if (res.min_distance < best.distance_mm)
        best = {res.min_distance, name, impl_->names[i], false};
    }
  };
  for (const Capsule& c : capsules) {
    auto obj = CapsuleObject(c);
    consider(*obj, c.name, {c.a, c.b});
  }
  fcl::CollisionObjectd probe(
      std::make_shared<fcl::Boxd>(2 * box.half.x(), 2 * box.half.y(), 2 * box.half.z()),
      fcl::Transform3d(box.X.matrix()));
  consider(probe, "probe", {box.X.translation()});
  return best;
}

}  // namespace povscan::robot
