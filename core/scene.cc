#include "core/scene.h"

#include <algorithm>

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

const EnumNames<AlbedoPattern>& AlbedoPatternNames() {
  static const EnumNames<AlbedoPattern> names = {{"none", AlbedoPattern::kNone},
                                                 {"stripes", AlbedoPattern::kStripes},
                                                 {"checker", AlbedoPattern::kChecker}};
  return names;
}

double AlbedoTexture::At(const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d q = p_W - origin;
  switch (pattern) {
    case AlbedoPattern::kNone:
      return 0;
    case AlbedoPattern::kStripes:
      return std::sin(2 * M_PI * direction.dot(q) / period_mm);
    case AlbedoPattern::kChecker: {
      const Eigen::Vector3d c = (q / period_mm).array().floor();
      return std::fmod(std::abs(c.sum()), 2.0) < 0.5 ? 1 : -1;
    }
  }
  return 0;
}

double Material::AlbedoAt(const Eigen::Vector3d& p_W) const {
  return albedo * (1 + texture.contrast * texture.At(p_W));
}

Material Workpiece::PartMaterial(size_t k) const {
  if (k < materials.size()) return materials[k];
  Material m;
  m.albedo = albedo;
  return m;
}

bool Workpiece::UniformLambertian() const {
  for (size_t k = 0; k < materials.size(); ++k)
    if (!materials[k].Lambertian() || materials[k].albedo != albedo ||
        materials[k].texture.pattern != AlbedoPattern::kNone)
      return false;
  return true;
}

double Workpiece::PeakResponse() const {
  double peak = materials.empty() ? albedo : 0;
  for (const Material& m : materials) {
    const double swing = m.texture.pattern == AlbedoPattern::kNone ? 0 : m.texture.contrast;
    const double tint = m.metal_colour < 1 ? std::max(1.0, m.metal_colour * (1 + swing)) : 1.0;
    peak = std::max(peak, m.albedo * (1 + swing) + m.specular * tint);
  }
  return peak;
}

bool Workpiece::Reflects() const {
  for (const Material& m : materials)
    if (m.reflection > 0) return true;
  return false;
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

// A material's `texture:` over `base` (each key optional; `direction` is made unit).
AlbedoTexture ReadAlbedoTexture(const YamlNode& node, const AlbedoTexture& base) {
  AlbedoTexture t = base;
  YamlMap m(node);
  m.GetEnum("pattern", &t.pattern, AlbedoPatternNames());
  m.Get("period_mm", &t.period_mm, {1e-3, kWorldLimitMm, true, true});
  m.Get("contrast", &t.contrast, Between(0, 1));
  m.Get("direction", &t.direction);
  m.Get("origin", &t.origin);
  m.Finish();
  // With no pattern the other keys would do nothing: refused rather than ignored.
  if (t.pattern == AlbedoPattern::kNone)
    for (const char* key : {"period_mm", "contrast", "direction", "origin"})
      POVSCAN_THROW_UNLESS(!m.Has(key),
                           node.Child(key).Source(),
                           "key '",
                           key,
                           "': has no effect with texture pattern none; remove it or give a "
                           "pattern (stripes, checker)");
  const Eigen::Vector3d unit = t.direction.stableNormalized();
  POVSCAN_THROW_UNLESS(
      t.direction.allFinite() && unit.allFinite() && std::abs(unit.norm() - 1) < 1e-9,
      m.Has("direction") ? node.Child("direction").Source() : node.Source(),
      "key 'direction': [",
      t.direction.transpose(),
      "] is not a direction; expected a non-zero vector");
  t.direction = unit;
  if (m.Has("origin")) CheckInWorld(node.Child("origin"), t.origin);
  return t;
}

}  // namespace

Material ReadMaterial(const YamlNode& node, const Material& base) {
  Material out = base;
  YamlMap m(node);
  m.Get("albedo", &out.albedo, Between(0, 1));
  m.Get("specular", &out.specular, Between(0, 100));
  m.Get("roughness", &out.roughness, {0, 1, false, true});
  m.Get("metal_colour", &out.metal_colour, {0, 1, false, true});
  m.Get("reflection", &out.reflection, Between(0, 1));
  if (auto t = m.Maybe("texture")) out.texture = ReadAlbedoTexture(*t, base.texture);
  m.Finish();
  const double swing = out.texture.pattern == AlbedoPattern::kNone ? 0 : out.texture.contrast;
  POVSCAN_THROW_UNLESS(out.albedo * (1 + swing) <= 1,
                       node.Source(),
                       "key 'texture.contrast': albedo ",
                       out.albedo,
                       " with texture contrast ",
                       swing,
                       " reaches ",
                       out.albedo * (1 + swing),
                       "; expected albedo x (1 + contrast) <= 1");
  return out;
}

namespace {

// Reads one part; its `material:` (if any) over `base` goes to *material.
Solid ReadSolid(const YamlNode& entry, const Material& base, Material* material) {
  POVSCAN_THROW_UNLESS(entry.IsMap() && entry.raw().size() == 1,
                       entry.Source(),
                       "each part is a map with one key: box, sphere, cylinder or mesh");
  POVSCAN_THROW_UNLESS(entry.raw().begin()->first.IsScalar(),
                       entry.Source(),
                       "each part is a map with one key: box, sphere, cylinder or mesh");
  const std::string kind = entry.raw().begin()->first.as<std::string>();
  const YamlNode body = entry.Child(kind);
  YamlMap m(body);
  const auto own = m.Maybe("material");
  *material = own ? ReadMaterial(*own, base) : base;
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
  Material base;
  base.albedo = w.albedo;
  if (auto mat = m.Maybe("material")) {
    POVSCAN_THROW_UNLESS(!(m.Has("albedo") && mat->IsMap() && YamlMap(*mat).Has("albedo")),
                         mat->Child("albedo").Source(),
                         "the albedo is given twice: as workpiece.albedo and here");
    base = ReadMaterial(*mat, base);
    w.albedo = base.albedo;
  }
  const YamlNode parts = m.Need("parts");
  for (const YamlNode& e : parts.Elements()) {
    w.materials.emplace_back();
    w.parts.push_back(ReadSolid(e, base, &w.materials.back()));
  }
  POVSCAN_THROW_UNLESS(!w.parts.empty(), parts.Source(), "the workpiece needs at least one part");
  m.Finish();
  return w;
}

}  // namespace povscan
