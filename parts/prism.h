#pragma once
// Closed triangle meshes of the features a mould has: a convex footprint swept up through a stack
// of rings (its outline offset inwards for a draft, rounded into fillets), and the mitred frame
// that walls a rectangular pocket. Every mesh is closed and its triangles face outwards, so that
// the POV-Ray scene and the ray-cast truth see the same solid.

#include <Eigen/Core>
#include <vector>

#include "core/scene.h"

namespace povscan::parts {

/// A convex polygon in the xy plane, counter-clockwise, without repeated vertices.
using Polygon = std::vector<Eigen::Vector2d>;

/// `poly` with every edge moved inwards along its normal by `d` (outwards for d < 0), the
/// corners mitred. Throws Error if the result is not a convex counter-clockwise polygon (an inset
/// past the polygon's inradius).
Polygon OffsetConvex(const Polygon& poly, double d);

/// The radius of the largest circle about the polygon's vertex centroid inside it.
double Inradius(const Polygon& poly);

/// A rectangle of half sizes `half` about `centre`, turned by `angle_rad` (counter-clockwise).
Polygon Rectangle(const Eigen::Vector2d& centre, const Eigen::Vector2d& half, double angle_rad);

/// A regular polygon of `sides` vertices on a circle of `radius` about `centre`.
Polygon RegularPolygon(const Eigen::Vector2d& centre, double radius, int sides);

/// One ring of a stack: the outline at height z.
struct Ring {
  Polygon outline;
  double z{0};
};

/// The closed mesh through `rings` (bottom to top, heights increasing, every outline with the
/// same vertex count and the same vertex correspondence), capped below the first and above the
/// last. Throws Error for fewer than two rings or outlines that do not match.
MeshSolid RingStack(const std::vector<Ring>& rings);

/// How a boss's or rib's side leaves the floor and meets its top.
struct SideProfile {
  double height_mm{10};      ///< Top above the foot.
  double draft_deg{0};       ///< The side leans inwards by this much from vertical.
  double top_fillet_mm{0};   ///< Radius of the convex round between the side and the top.
  double foot_fillet_mm{0};  ///< Radius of the concave round between the floor and the side.
  int arc_steps{4};          ///< Straight segments per fillet.
};

/// The side's (inset, height) points from the foot (height 0) to the top's edge: inset is how far
/// the outline has moved inwards (negative on a foot fillet, which flares out). Both fillets are
/// tangent to the drafted side and to the floor or the top.
std::vector<Eigen::Vector2d> ProfilePoints(const SideProfile& profile);

/// A boss (or rib, or wall) standing on the floor at `floor_z`: `footprint` swept up `profile`,
/// its bottom 1 mm below the floor so that the union has no coplanar faces.
MeshSolid Boss(const Polygon& footprint, const SideProfile& profile, double floor_z);

/// The four mitred sides walling a pocket: inner outline a rectangle of half sizes `inner_half`
/// (turned by `angle_rad` about `centre`) widening upwards by `inner_draft_deg`, walls
/// `thickness_mm` thick at the foot, outer faces leaning in by `outer_draft_deg`, `depth_mm` tall
/// above `floor_z` (and 1 mm below it).
std::vector<MeshSolid> PocketFrame(const Eigen::Vector2d& centre,
                                   const Eigen::Vector2d& inner_half,
                                   double angle_rad,
                                   double thickness_mm,
                                   double depth_mm,
                                   double inner_draft_deg,
                                   double outer_draft_deg,
                                   double floor_z);

/// A spherical cap of `radius` on the floor at `floor_z`, `cap_mm` high, its base circle about
/// `centre`: rings of `sides` vertices every 6 degrees of polar angle (at least 3), a flat top
/// 0.01 mm below the apex, the bottom 1 mm below the floor. Faceted: the mesh is the part, and the
/// truth.
MeshSolid Dome(
    const Eigen::Vector2d& centre, double radius, double cap_mm, double floor_z, int sides = 32);

/// The mesh's signed volume (positive when closed and facing outwards).
double SignedVolume(const MeshSolid& mesh);

/// True if every edge is shared by exactly two triangles running along it in opposite directions.
bool IsClosedManifold(const MeshSolid& mesh);

}  // namespace povscan::parts
