#pragma once
// Stage 2's model of the part as a mesh of stage 1's own profiles (#18 s.4): each stage-1 pass
// is a range image over (frame, column) per camera, and neighbouring samples of it are joined
// into triangles, so a drafted flank keeps the slope that stage 1 measured instead of the height
// map's flat step at a cell's highest point. Where no triangle is kept (occlusions, depth
// discontinuities) a height map of each cell's lowest point, lowered, stands behind it.
// docs/adaptive.md, "Stage 2" and "Stage 2 on stage 1's profiles", give the reasoning and the
// measurements.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/scene.h"
#include "core/yaml_reader.h"
#include "planner/height_map.h"

namespace povscan::planner {

/// How stage 2 models what stage 1 measured (`adaptive.stage2_model`).
enum class Stage2Model {
  kHeightMap,    ///< The stage-1 height map's mesh (HeightMap::ToMesh), as the paper's grid.
  kProfileMesh,  ///< The mesh of stage 1's profiles in front of a lowered height map.
};
/// Names: height_map, profile_mesh.
const EnumNames<Stage2Model>& Stage2ModelNames();

/// The profile mesh's view limit, deg, for a sensor that measures up to `max_incidence_deg`
/// (coverage.max_incidence_deg): a triangle further than this from facing its laser origin spans
/// a depth discontinuity. 5 deg beyond it (at most 89), so no measurable surface is dropped.
inline double ProfileViewLimitDeg(double max_incidence_deg) {
  return std::min(89.0, max_incidence_deg + 5);
}

/// One scanned pass as the profile mesh needs it.
struct ProfilePass {
  const cloud::PointCloud* cloud{nullptr};  ///< Its points, frames numbered within the pass.
  std::vector<Eigen::Vector3d> origins;     ///< The laser origin O of each of its frames.
};

/// The triangles of neighbouring samples of each pass's range image (consecutive frames of one
/// camera, joined in column order), each kept only where it faces its laser origin within
/// `max_view_deg` (a steeper one spans a depth discontinuity seen edge on, not a surface).
MeshSolid ProfileMesh(const std::vector<ProfilePass>& passes, double max_view_deg);

/// The workpiece stage 2 plans on. kHeightMap: the mesh of `highest`. kProfileMesh: the profile
/// mesh of `passes` in front of a backstop, the height map of each cell's lowest point of
/// `points` on `highest`'s grid, each cell flat (so it lies below every point in it) and lowered
/// by the smaller cell side; its skirt reaches `floor_z` less that. No triangle kept (a single
/// frame, say): the mesh of `highest`, as kHeightMap.
Workpiece Stage2Workpiece(Stage2Model model,
                          const HeightMap& highest,
                          const cloud::PointCloud& points,
                          const std::vector<ProfilePass>& passes,
                          double max_view_deg,
                          double floor_z);

}  // namespace povscan::planner
