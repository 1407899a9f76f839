#pragma once
// The scene description: the workpiece as a union of solids in the world frame (mm, z up).

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan {

/// An axis-aligned box.
struct BoxSolid {
  Eigen::Vector3d min{0, 0, 0};
  Eigen::Vector3d max{1, 1, 1};
};
/// A sphere.
struct SphereSolid {
  Eigen::Vector3d center{0, 0, 0};
  double radius{1};
};
/// A capped cylinder from `from` to `to`.
struct CylinderSolid {
  Eigen::Vector3d from{0, 0, 0};
  Eigen::Vector3d to{0, 0, 1};
  double radius{1};
};
/// A closed triangle mesh; vertices already placed in the world frame.
struct MeshSolid {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string source;  ///< The file it was read from, for messages.
};

/// One solid of the workpiece union.
using Solid = std::variant<BoxSolid, SphereSolid, CylinderSolid, MeshSolid>;

/// How a part's albedo varies over it (#14 s.2: paint, machining marks).
enum class AlbedoPattern {
  kNone,     ///< Uniform albedo.
  kStripes,  ///< t = sin(2 pi (d.(p - origin)) / period): parallel marks across d.
  kChecker,  ///< t = +1 or -1 on the cubes of edge `period` from `origin` (sharp albedo edges).
};
/// Names: none, stripes, checker.
const EnumNames<AlbedoPattern>& AlbedoPatternNames();

/// An albedo texture fixed to the part: albedo x (1 + contrast t(p)), t in [-1, 1], p in the
/// workpiece's frame (the world's, or the rotary table's where there is one).
struct AlbedoTexture {
  AlbedoPattern pattern{AlbedoPattern::kNone};  ///< kNone: no texture.
  double period_mm{2};                          ///< The stripes' period or the checker's edge.
  double contrast{0.5};                         ///< 0..1; albedo x (1 + contrast) must be <= 1.
  Eigen::Vector3d direction{1, 0, 0};           ///< Stripes: across them (unit, world frame).
  Eigen::Vector3d origin{0, 0, 0};              ///< Where t's phase (or a cube's corner) starts.

  /// t(p_W), in [-1, 1] (0 with no pattern).
  double At(const Eigen::Vector3d& p_W) const;
};

/// How a part's surface answers light: POV-Ray 3.7's finish terms (docs/materials.md derives how
/// each follows the laser sheet). The default is the Lambertian surface of albedo 0.6.
struct Material {
  double albedo{0.6};      ///< Lambertian (diffuse) reflectance, 0..1.
  double specular{0};      ///< Highlight strength (POV-Ray `specular`, Blinn's lobe), 0..100.
  double roughness{0.05};  ///< POV-Ray `roughness`, (0, 1]: the lobe is (N.H)^(1 / roughness).
  double metal_colour{1};  ///< The highlight's colour at normal incidence (POV-Ray `metallic`),
                           ///< (0, 1]; 1 = the laser's own colour, as a dielectric's highlight.
  double reflection{0};    ///< Mirror reflectance (POV-Ray `reflection`), 0..1.
  AlbedoTexture texture;   ///< The albedo's variation over the part (none by default).

  /// The albedo at world point p_W: albedo x (1 + contrast t(p_W)).
  double AlbedoAt(const Eigen::Vector3d& p_W) const;
  /// True if only the Lambertian term is on (no highlight, no mirror).
  bool Lambertian() const { return specular == 0 && reflection == 0; }
};

/// The part being scanned: a union of solids, each with its material.
struct Workpiece {
  double albedo{0.6};               ///< Lambertian reflectance, 0..1, of parts without a material.
  std::vector<Solid> parts;         ///< The union's members, world frame.
  std::vector<Material> materials;  ///< One per part, or empty: every part Lambertian of albedo.

  /// The axis-aligned bounds of all parts.
  Eigen::AlignedBox3d Bounds() const;
  /// The material of part k (materials[k], or the Lambertian one of `albedo`).
  Material PartMaterial(size_t k) const;
  /// True if every part is Lambertian of `albedo`: the scene is written as before materials.
  bool UniformLambertian() const;
  /// The most light a part sends a camera per unit of the sheet's irradiance pattern: the
  /// largest albedo (1 + contrast) + specular x tint (the diffuse cosine and the lobe are at most
  /// 1; a textured metal's highlight is tinted by its pigment, up to metal_colour (1 + contrast)).
  double PeakResponse() const;
  /// True if some part mirrors light (the camera may see the stripe off the lit surface).
  bool Reflects() const;
};

/// The world povscan models: every coordinate of the part (and the table) lies within +-1 km of
/// the origin. Beyond it the ground truth's float ray casting has no millimetres left (at 1e6 mm
/// a float's step is 0.06 mm) and larger values overflow it.
constexpr double kWorldLimitMm = 1e6;

/// Throws Error at `node` unless every coordinate of `p` is within +-kWorldLimitMm.
void CheckInWorld(const YamlNode& node, const Eigen::Vector3d& p);

/// A closed triangle mesh of the parallelepiped with one corner at `origin` and edge vectors the
/// columns of `edges` (outward-facing triangles when the edges are right-handed).
MeshSolid MakeBoxMesh(const Eigen::Vector3d& origin, const Eigen::Matrix3d& edges);

/// Reads `{ xyz: [x, y, z], ypr: [yaw, pitch, roll] }` (mm, degrees, Z-Y-Z); both keys optional.
RigidTransform ReadPose(const YamlNode& node);

/// Reads a `material:` map over `base` (keys albedo, specular, roughness, metal_colour,
/// reflection; unknown keys are errors).
Material ReadMaterial(const YamlNode& node, const Material& base);

/// Reads the `workpiece:` map; mesh paths resolve against the YAML file's folder. `material:` (the
/// default of every part, its albedo `albedo`'s) and each part's own `material:` are optional.
Workpiece LoadWorkpiece(const YamlNode& node);

}  // namespace povscan
