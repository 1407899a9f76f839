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

/// The part being scanned: a union of solids with one Lambertian albedo.
struct Workpiece {
  double albedo{0.6};        ///< Lambertian reflectance, 0..1.
  std::vector<Solid> parts;  ///< The union's members, world frame.

  /// The axis-aligned bounds of all parts.
  Eigen::AlignedBox3d Bounds() const;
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

/// Reads the `workpiece:` map; mesh paths resolve against the YAML file's folder.
Workpiece LoadWorkpiece(const YamlNode& node);

}  // namespace povscan
