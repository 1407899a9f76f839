#include "planner/profile_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace povscan::planner {

using Eigen::Vector3d;

const EnumNames<Stage2Model>& Stage2ModelNames() {
  static const EnumNames<Stage2Model> names = {{"height_map", Stage2Model::kHeightMap},
                                               {"profile_mesh", Stage2Model::kProfileMesh}};
  return names;
}

namespace {

// One camera's samples of one frame: (column, vertex index), in column order.
using Profile = std::vector<std::pair<int, int>>;

// Joins the profiles of two consecutive frames into a strip of triangles (the zipper of two
// polylines ordered by column: each step advances the one whose next column comes first), each
// kept if it faces `origin` within the view limit.
void Zip(
    const Profile& a, const Profile& b, const Vector3d& origin, double cos_view, MeshSolid* m) {
  auto keep = [&](int i, int j, int k) {
    const Vector3d& p = m->vertices[i];
    const Vector3d n = (m->vertices[j] - p).cross(m->vertices[k] - p);
    const Vector3d v = origin - (p + m->vertices[j] + m->vertices[k]) / 3;
    const double nn = n.norm(), vn = v.norm();
    if (nn < 1e-12 || vn < 1e-12) return;
    if (std::abs(n.dot(v)) < cos_view * nn * vn) return;
    m->triangles.emplace_back(i, j, k);
  };
  if (a.empty() || b.empty()) return;
  size_t i = 0, j = 0;
  while (i + 1 < a.size() || j + 1 < b.size()) {
    const bool step_a = j + 1 >= b.size() || (i + 1 < a.size() && a[i + 1].first <= b[j + 1].first);
    if (step_a) {
      keep(a[i].second, a[i + 1].second, b[j].second);
      ++i;
    } else {
      keep(a[i].second, b[j + 1].second, b[j].second);
      ++j;
    }
  }
}

}  // namespace

MeshSolid ProfileMesh(const std::vector<ProfilePass>& passes, double max_view_deg) {
  MeshSolid m;
  m.source = "stage-1 profiles";
  const double cos_view = std::cos(max_view_deg * M_PI / 180);
  for (const ProfilePass& pass : passes) {
    // (camera, frame) -> its profile; a std::map keeps them in frame order per camera.
    std::map<std::pair<int, uint32_t>, Profile> profiles;
    for (const auto& q : *pass.cloud) {
      if (q.frame >= pass.origins.size()) continue;  // no pose: cannot judge its triangles
      m.vertices.push_back(q.p_W);
      profiles[{q.camera, q.frame}].emplace_back(q.column, static_cast<int>(m.vertices.size()) - 1);
    }
    for (auto& [key, profile] : profiles) std::sort(profile.begin(), profile.end());
    for (auto it = profiles.begin(); it != profiles.end(); ++it) {
      const auto next = std::next(it);
      if (next == profiles.end() || next->first.first != it->first.first ||
          next->first.second != it->first.second + 1)
        continue;
      Zip(it->second, next->second, pass.origins[it->first.second], cos_view, &m);
    }
  }
  return m;
}

Workpiece Stage2Workpiece(Stage2Model model,
                          const HeightMap& highest,
                          const cloud::PointCloud& points,
                          const std::vector<ProfilePass>& passes,
                          double max_view_deg,
                          double floor_z) {
  const Workpiece map{0.6, {highest.ToMesh(floor_z)}, {}};
  if (model == Stage2Model::kHeightMap) return map;
  MeshSolid front = ProfileMesh(passes, max_view_deg);
  if (front.triangles.empty()) return map;
  const HeightMap lowest = BuildHeightMap(points, highest.grid, 2, CellHeight::kLowest);
  MeshSolid back = lowest.ToMesh(floor_z, true);
  for (auto& v : back.vertices) v.z() -= lowest.grid.MinCell();
  back.source = "stage-1 height map (lowest points, flat cells, lowered a cell)";
  return Workpiece{0.6, {std::move(front), std::move(back)}, {}};
}

}  // namespace povscan::planner
