#include "planner/fov_model.h"

#include <algorithm>
#include <cmath>

namespace povscan::planner {

bool FovTrapezoid::Contains(const Point2& p) const {
  const double depth = -p.y();
  if (depth < near_mm - 1e-9 || depth > far_mm + 1e-9) return false;
  return std::abs(p.x()) <= HalfWidthAt(depth) + 1e-9;
}

double FovTrapezoid::HalfWidthAt(double depth) const {
  const double u = (depth - near_mm) / (far_mm - near_mm);
  return half_near_mm + u * (half_far_mm - half_near_mm);
}

FovTrapezoid FovTrapezoid::CutAbove(double depth) const {
  FovTrapezoid t = *this;
  if (depth <= near_mm) return t;
  t.near_mm = std::min(depth, far_mm);
  t.half_near_mm = HalfWidthAt(t.near_mm);
  return t;
}

double FovTrapezoid::SideAngle() const {
  return std::atan2(half_far_mm, far_mm + apex.y());  // from O' down to the far right corner
}

FovTrapezoid MakeFovTrapezoid(const Probe& probe) {
  const FieldOfView v = ComputeFieldOfView(probe, 0);
  FovTrapezoid t;
  t.near_mm = v.near_mm;
  t.far_mm = v.far_mm;
  t.half_near_mm = 0.5 * v.width_near_mm;
  t.half_far_mm = 0.5 * v.width_far_mm;
  t.apex = {v.apex_P.x(), -v.apex_P.z()};
  for (const auto& c : probe.cameras)
    t.cameras.push_back({c.X_PC.translation().x(), -c.X_PC.translation().z()});
  return t;
}

PlaneVisibility Visibility(const FovTrapezoid& fov, const std::vector<Point2>& profile) {
  PlaneVisibility v;
  const size_t n = profile.size();
  v.in_trapezoid.resize(n);
  for (size_t i = 0; i < n; ++i) v.in_trapezoid[i] = fov.Contains(profile[i]);
  v.laser_reaches = VisibleFrom(fov.laser, profile);
  v.camera_sees.assign(n, false);
  for (const auto& c : fov.cameras) {
    const auto seen = VisibleFrom(c, profile);
    for (size_t i = 0; i < n; ++i) v.camera_sees[i] = v.camera_sees[i] || seen[i];
  }
  v.measured.resize(n);
  for (size_t i = 0; i < n; ++i)
    v.measured[i] = v.in_trapezoid[i] && v.laser_reaches[i] && v.camera_sees[i];
  return v;
}

double NextPassCentre(double last_detected_x, const FovTrapezoid& fov) {
  return last_detected_x - fov.UpperLeft().x();
}

}  // namespace povscan::planner
