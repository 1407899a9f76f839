#include "core/sheet_of_light_target.h"

#include <array>

#include "core/calibration_target.h"
#include "core/error.h"

namespace povscan {

using Eigen::Vector3d;

namespace {

// A closed convex hexahedron from its 8 vertices indexed as MakeBoxMesh's (bit 0: +x, bit 1: +y,
// bit 2: top), with MakeBoxMesh's outward face table.
MeshSolid Hexahedron(const std::array<Vector3d, 8>& v, const RigidTransform& X_WT) {
  MeshSolid m = MakeBoxMesh(Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (int k = 0; k < 8; ++k) m.vertices[k] = X_WT * v[k];
  m.source = "sheet-of-light target";
  return m;
}

// The hexahedron over the rectangle [x0, x1] x [y0, y1] at z = 0 whose top corner over (x, y)
// is top(k) (k as in Hexahedron).
template <typename Top>
std::array<Vector3d, 8> Prism(double x0, double x1, double y0, double y1, Top top) {
  std::array<Vector3d, 8> v;
  for (int k = 0; k < 8; ++k) v[k] = k & 4 ? top(k) : Vector3d(k & 1 ? x1 : x0, k & 2 ? y1 : y0, 0);
  return v;
}

}  // namespace

Eigen::Vector2d SheetOfLightTarget::PyramidCentre_T() const {
  const double y0 = -0.5 * plate_length_mm + 2 * margin_mm + ramp_length_mm;
  return {0, y0 + 0.5 * pyramid_base_mm};
}

std::vector<MeshSolid> SheetOfLightTarget::Solids_W() const {
  const double hw = 0.5 * plate_width_mm, hl = 0.5 * plate_length_mm;
  std::vector<MeshSolid> out;
  std::array<Vector3d, 8> plate;
  for (int k = 0; k < 8; ++k)
    plate[k] = Vector3d(k & 1 ? hw : -hw, k & 2 ? hl : -hl, k & 4 ? 0 : -plate_thickness_mm);
  out.push_back(Hexahedron(plate, X_WT));
  const double x0 = -hw + margin_mm, x1 = hw - margin_mm;
  const double y0 = -hl + margin_mm, y1 = y0 + ramp_length_mm;
  out.push_back(Hexahedron(
      Prism(x0,
            x1,
            y0,
            y1,
            [&](int k) {
              return Vector3d(k & 1 ? x1 : x0, k & 2 ? y1 : y0, k & 1 ? ramp_high_mm : ramp_low_mm);
            }),
      X_WT));
  const Eigen::Vector2d c = PyramidCentre_T();
  const double b = 0.5 * pyramid_base_mm, t = 0.5 * pyramid_top_mm;
  out.push_back(Hexahedron(Prism(c.x() - b,
                                 c.x() + b,
                                 c.y() - b,
                                 c.y() + b,
                                 [&](int k) {
                                   return Vector3d(c.x() + (k & 1 ? t : -t),
                                                   c.y() + (k & 2 ? t : -t),
                                                   pyramid_height_mm);
                                 }),
                           X_WT));
  return out;
}

std::vector<std::array<Vector3d, 3>> SheetOfLightTarget::Triangles_W() const {
  std::vector<std::array<Vector3d, 3>> out;
  for (const MeshSolid& m : Solids_W())
    for (const auto& t : m.triangles)
      out.push_back({m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]});
  return out;
}

SheetOfLightTarget LoadSheetOfLightTarget(const YamlNode& node) {
  YamlMap m(node);
  SheetOfLightTarget t;
  m.Get("plate_width_mm", &t.plate_width_mm, TargetLength());
  m.Get("plate_length_mm", &t.plate_length_mm, TargetLength());
  m.Get("plate_thickness_mm", &t.plate_thickness_mm, TargetLength());
  m.Get("ramp_length_mm", &t.ramp_length_mm, TargetLength());
  m.Get("ramp_low_mm", &t.ramp_low_mm, TargetLength());
  m.Get("ramp_high_mm", &t.ramp_high_mm, TargetLength());
  m.Get("pyramid_base_mm", &t.pyramid_base_mm, TargetLength());
  m.Get("pyramid_top_mm", &t.pyramid_top_mm, TargetLength());
  m.Get("pyramid_height_mm", &t.pyramid_height_mm, TargetLength());
  m.Get("margin_mm", &t.margin_mm, Between(0, kMaxTargetSideMm));
  m.Get("albedo", &t.albedo, Between(0.05, 1));
  const std::optional<YamlNode> pose = m.Maybe("pose");
  if (pose) t.X_WT = ReadPose(*pose);
  m.Finish();
  const std::string src = node.Source();
  POVSCAN_THROW_UNLESS(t.ramp_high_mm > t.ramp_low_mm + 1,
                       src,
                       "ramp_high_mm must exceed ramp_low_mm by 1 mm or more (a flat ramp is a "
                       "plane, which leaves the laser plane's tilt along the line unobservable)");
  POVSCAN_THROW_UNLESS(
      t.pyramid_top_mm < t.pyramid_base_mm, src, "pyramid_top_mm must be below pyramid_base_mm");
  POVSCAN_THROW_UNLESS(
      t.pyramid_base_mm + 2 * t.margin_mm <= t.plate_width_mm &&
          t.ramp_length_mm + t.pyramid_base_mm + 3 * t.margin_mm <= t.plate_length_mm &&
          2 * t.margin_mm < t.plate_width_mm,
      src,
      "the ramp and the pyramid (with margin_mm around them) do not fit on the ",
      t.plate_width_mm,
      " x ",
      t.plate_length_mm,
      " mm plate");
  std::vector<Vector3d> corners;
  for (const MeshSolid& solid : t.Solids_W())
    corners.insert(corners.end(), solid.vertices.begin(), solid.vertices.end());
  CheckTargetInWorld(node, corners, pose);
  return t;
}

}  // namespace povscan
