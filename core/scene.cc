#include "core/scene.h"

#include "core/error.h"
#include "core/stl_io.h"

namespace povscan {

Eigen::AlignedBox3d Workpiece::Bounds() const {
  Eigen::AlignedBox3d b;
  for (const Solid& s : parts) {
    std::visit(
        [&](const auto& p) {
          using T = std::decay_t<decltype(p)>;
          if constexpr (std::is_same_v<T, BoxSolid>) {
            b.extend(p.min);
            b.extend(p.max);
          } else if constexpr (std::is_same_v<T, SphereSolid>) {
            b.extend(p.center - Eigen::Vector3d::Constant(p.radius));
            b.extend(p.center + Eigen::Vector3d::Constant(p.radius));
          } else if constexpr (std::is_same_v<T, CylinderSolid>) {
            // Conservative: the caps' bounding spheres.
            for (const auto& c : {p.from, p.to}) {
              b.extend(c - Eigen::Vector3d::Constant(p.radius));
              b.extend(c + Eigen::Vector3d::Constant(p.radius));
            }
          } else {
            for (const auto& v : p.vertices) b.extend(v);
          }
        },
        s);
  }
  return b;
}

MeshSolid MakeBoxMesh(const Eigen::Vector3d& origin, const Eigen::Matrix3d& edges) {
  MeshSolid m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back(origin + (k & 1 ? 1.0 : 0.0) * edges.col(0) +
                         (k & 2 ? 1.0 : 0.0) * edges.col(1) + (k & 4 ? 1.0 : 0.0) * edges.col(2));
  const int f[12][3] = {{0, 2, 1},
                        {1, 2, 3},
                        {4, 5, 6},
                        {5, 7, 6},
                        {0, 1, 4},
                        {1, 5, 4},
                        {2, 6, 3},
                        {3, 6, 7},
                        {0, 4, 2},
                        {2, 4, 6},
                        {1, 3, 5},
                        {3, 7, 5}};
  for (const auto& t : f) m.triangles.emplace_back(t[0], t[1], t[2]);
  m.source = "box mesh";
  return m;
}

void CheckInWorld(const YamlNode& node, const Eigen::Vector3d& p) {
  POVSCAN_THROW_UNLESS((p.array().abs() <= kWorldLimitMm).all(),
                       node.Source(),
                       "[",
                       p.transpose(),
                       "] lies outside the modelled world (coordinates within +-",
                       kWorldLimitMm,
                       " mm)");
}

RigidTransform ReadPose(const YamlNode& node) {
  YamlMap m(node);
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), ypr = Eigen::Vector3d::Zero();
  m.Get("xyz", &xyz);
  m.Get("ypr", &ypr);
  m.Finish();
  return ToTransform({xyz.x(), xyz.y(), xyz.z(), ypr.x(), ypr.y(), ypr.z()});
}

namespace {

Solid ReadSolid(const YamlNode& entry) {
  POVSCAN_THROW_UNLESS(entry.IsMap() && entry.raw().size() == 1,
                       entry.Source(),
                       "each part is a map with one key: box, sphere, cylinder or mesh");
  POVSCAN_THROW_UNLESS(entry.raw().begin()->first.IsScalar(),
                       entry.Source(),
                       "each part is a map with one key: box, sphere, cylinder or mesh");
  const std::string kind = entry.raw().begin()->first.as<std::string>();
  const YamlNode body = entry.Child(kind);
  YamlMap m(body);
  if (kind == "box") {
    BoxSolid b;
    m.Require("min", &b.min);
    m.Require("max", &b.max);
    m.Finish();
    CheckInWorld(body.Child("min"), b.min);
    CheckInWorld(body.Child("max"), b.max);
    POVSCAN_THROW_UNLESS((b.max.array() > b.min.array()).all(),
                         body.Source(),
                         "box max must exceed min on every axis; got min [",
                         b.min.transpose(),
                         "] max [",
                         b.max.transpose(),
                         "]");
    return b;
  }
  if (kind == "sphere") {
    SphereSolid s;
    m.Require("center", &s.center);
    m.Require("radius", &s.radius, {0, kWorldLimitMm, false, true});
    m.Finish();
    CheckInWorld(body.Child("center"), s.center);
    return s;
  }
  if (kind == "cylinder") {
    CylinderSolid c;
    m.Require("from", &c.from);
    m.Require("to", &c.to);
    m.Require("radius", &c.radius, {0, kWorldLimitMm, false, true});
    m.Finish();
    CheckInWorld(body.Child("from"), c.from);
    CheckInWorld(body.Child("to"), c.to);
    POVSCAN_THROW_UNLESS(
        (c.to - c.from).norm() > 1e-9, body.Source(), "cylinder 'from' and 'to' coincide");
    return c;
  }
  if (kind == "mesh") {
    const std::filesystem::path file = m.Need("file").AsPath();
    RigidTransform X_WM = RigidTransform::Identity();
    if (auto pose = m.Maybe("pose")) X_WM = ReadPose(*pose);
    double scale = 1.0;
    m.Get("scale", &scale, Positive());
    m.Finish();
    MeshSolid mesh;
    try {
      mesh = ReadStl(file);
    } catch (const Error& e) {
      throw Error(body.Child("file").Source(), e.what());
    }
    for (auto& v : mesh.vertices) {
      v = X_WM * (scale * v);
      CheckInWorld(body, v);  // the pose and scale place it
    }
    return mesh;
  }
  throw Error(entry.Source(),
              Str("unknown part type '", kind, "'; expected box, sphere, cylinder or mesh"));
}

}  // namespace

Workpiece LoadWorkpiece(const YamlNode& node) {
  Workpiece w;
  YamlMap m(node);
  m.Get("albedo", &w.albedo, Between(0, 1));
  const YamlNode parts = m.Need("parts");
  for (const YamlNode& e : parts.Elements()) w.parts.push_back(ReadSolid(e));
  POVSCAN_THROW_UNLESS(!w.parts.empty(), parts.Source(), "the workpiece needs at least one part");
  m.Finish();
  return w;
}

}  // namespace povscan
