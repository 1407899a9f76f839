#pragma once
// The target of povscan's material study (docs/material_study.md): a floor plate and one wall
// standing on it at a chosen angle, both long along y, so that a laser line along x runs over the
// floor and up the wall. On a shiny material the wall mirrors the floor's stripe (a ghost) and the
// floor mirrors the wall's. World frame: the floor's top at z = floor_top_mm, the wall's foot
// along the line x = foot_x_mm, z = floor_top_mm.

#include <Eigen/Core>

#include "core/scene.h"

namespace povscan {

/// A floor and a wall at `wall_angle_deg` to it, every dimension exact (mm).
struct CornerTarget {
  double wall_angle_deg{90};    ///< Between the floor and the wall's face, inside the corner, in
                                ///< (0, 180): 90 is a vertical wall, less leans back (a draft).
  double wall_height_mm{25};    ///< The wall's top above the floor.
  double foot_x_mm{10};         ///< Where the wall's face meets the floor.
  double floor_top_mm{10};      ///< The floor's top; the plate is 10 mm thick below it.
  double half_width_mm{45};     ///< The plate runs over x in [-half_width, +half_width].
  double half_length_mm{30};    ///< Both run over y in [-half_length, +half_length].
  double wall_thickness_mm{8};  ///< At the top, behind the face's top edge.

  /// Checks every field (angle in [20, 160], positive sizes, the wall on the plate); throws Error
  /// naming `source` and the field.
  void Check(const std::string& source) const;
  /// The floor plate.
  BoxSolid Floor() const;
  /// The wall: a closed convex hexahedron whose face leaves the floor at the foot at
  /// wall_angle_deg, its bottom 1 mm inside the plate (so that the union has no coplanar faces).
  MeshSolid Wall() const;
  /// The wall face's unit normal, pointing into the corner (towards -x for angles below 180).
  Eigen::Vector3d WallNormal() const;
};

}  // namespace povscan
