#include "core/corner_target.h"

#include <cmath>

#include "core/error.h"
#include "core/pose.h"

namespace povscan {

using Eigen::Vector3d;

void CornerTarget::Check(const std::string& source) const {
  auto positive = [&](double v, const char* name) {
    POVSCAN_THROW_UNLESS(std::isfinite(v) && v > 0 && v <= kWorldLimitMm,
                         source,
                         name,
                         " must be positive and finite (up to ",
                         kWorldLimitMm,
                         " mm); got ",
                         v);
  };
  POVSCAN_THROW_UNLESS(
      std::isfinite(wall_angle_deg) && wall_angle_deg >= 20 && wall_angle_deg <= 160,
      source,
      "wall_angle_deg must lie in [20, 160]; got ",
      wall_angle_deg);
  positive(wall_height_mm, "wall_height_mm");
  positive(half_width_mm, "half_width_mm");
  positive(half_length_mm, "half_length_mm");
  positive(wall_thickness_mm, "wall_thickness_mm");
  POVSCAN_THROW_UNLESS(std::isfinite(floor_top_mm) && std::abs(floor_top_mm) <= kWorldLimitMm,
                       source,
                       "floor_top_mm must be finite; got ",
                       floor_top_mm);
  const double run = wall_height_mm / std::tan(DegToRad(wall_angle_deg));
  const double x_lo = std::min(foot_x_mm, foot_x_mm + run);
  const double x_hi = std::max(foot_x_mm, foot_x_mm + run) + wall_thickness_mm;
  POVSCAN_THROW_UNLESS(std::isfinite(foot_x_mm) && x_lo > -half_width_mm && x_hi < half_width_mm,
                       source,
                       "the wall (x from ",
                       x_lo,
                       " to ",
                       x_hi,
                       " mm) must stand on the plate (x within +/-",
                       half_width_mm,
                       " mm)");
}

BoxSolid CornerTarget::Floor() const {
  BoxSolid b;
  b.min = Vector3d(-half_width_mm, -half_length_mm, floor_top_mm - 10);
  b.max = Vector3d(half_width_mm, half_length_mm, floor_top_mm);
  return b;
}

MeshSolid CornerTarget::Wall() const {
  // MakeBoxMesh's vertex order (bit 0: +x, bit 1: +y, bit 2: top) with its outward faces; the -x
  // face is the wall's face, sheared to the angle.
  const double cot = 1.0 / std::tan(DegToRad(wall_angle_deg));
  const double z_bottom = floor_top_mm - 1, z_top = floor_top_mm + wall_height_mm;
  const double face_bottom = foot_x_mm - cot, face_top = foot_x_mm + wall_height_mm * cot;
  const double back = std::max(face_bottom, face_top) + wall_thickness_mm;
  MeshSolid m = MakeBoxMesh(Vector3d::Zero(), Eigen::Matrix3d::Identity());
  for (int k = 0; k < 8; ++k) {
    const bool top = k & 4;
    const double face = top ? face_top : face_bottom;
    m.vertices[k] = Vector3d(
        k & 1 ? back : face, k & 2 ? half_length_mm : -half_length_mm, top ? z_top : z_bottom);
  }
  m.source = "corner target wall";
  return m;
}

Vector3d CornerTarget::WallNormal() const {
  const double a = DegToRad(wall_angle_deg);
  return Vector3d(-std::sin(a), 0, std::cos(a));
}

}  // namespace povscan
