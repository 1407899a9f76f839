#include "parts/prism.h"

#include <cmath>
#include <map>
#include <utility>

#include "core/error.h"
#include "core/pose.h"

namespace povscan::parts {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

double Cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The inward unit normal of the edge from a to b of a counter-clockwise polygon.
Vector2d InwardNormal(const Vector2d& a, const Vector2d& b) {
  const Vector2d e = (b - a).normalized();
  return {-e.y(), e.x()};
}

bool ConvexCounterClockwise(const Polygon& p) {
  const size_t n = p.size();
  if (n < 3) return false;
  for (size_t i = 0; i < n; ++i) {
    const Vector2d e0 = p[(i + 1) % n] - p[i], e1 = p[(i + 2) % n] - p[(i + 1) % n];
    if (!(Cross(e0, e1) > 0)) return false;
  }
  return true;
}

}  // namespace

Polygon OffsetConvex(const Polygon& poly, double d) {
  const size_t n = poly.size();
  POVSCAN_THROW_UNLESS(ConvexCounterClockwise(poly),
                       "OffsetConvex",
                       "the outline is not a convex counter-clockwise polygon (",
                       n,
                       " vertices)");
  Polygon out(n);
  for (size_t i = 0; i < n; ++i) {
    const Vector2d& prev = poly[(i + n - 1) % n];
    const Vector2d& next = poly[(i + 1) % n];
    const Vector2d n0 = InwardNormal(prev, poly[i]), n1 = InwardNormal(poly[i], next);
    // The meeting point of both edges moved by d: v + d (n0 + n1) / (1 + n0.n1).
    out[i] = poly[i] + d * (n0 + n1) / (1 + n0.dot(n1));
  }
  bool edges_kept = true;
  for (size_t i = 0; i < n; ++i)
    edges_kept = edges_kept && (poly[(i + 1) % n] - poly[i]).dot(out[(i + 1) % n] - out[i]) > 0;
  POVSCAN_THROW_UNLESS(edges_kept && ConvexCounterClockwise(out),
                       "OffsetConvex",
                       "an inset of ",
                       d,
                       " mm is past the outline's inradius ",
                       Inradius(poly),
                       " mm");
  return out;
}

double Inradius(const Polygon& poly) {
  Vector2d c = Vector2d::Zero();
  for (const auto& v : poly) c += v;
  c /= static_cast<double>(poly.size());
  double r = 1e300;
  for (size_t i = 0; i < poly.size(); ++i) {
    const Vector2d& a = poly[i];
    r = std::min(r, InwardNormal(a, poly[(i + 1) % poly.size()]).dot(c - a));
  }
  return r;
}

Polygon Rectangle(const Vector2d& centre, const Vector2d& half, double angle_rad) {
  const Eigen::Rotation2Dd R(angle_rad);
  Polygon p;
  for (const Vector2d& corner : {Vector2d(half.x(), -half.y()),
                                 Vector2d(half.x(), half.y()),
                                 Vector2d(-half.x(), half.y()),
                                 Vector2d(-half.x(), -half.y())})
    p.push_back(centre + R * corner);
  return p;
}

Polygon RegularPolygon(const Vector2d& centre, double radius, int sides) {
  Polygon p;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    p.push_back(centre + radius * Vector2d(std::cos(a), std::sin(a)));
  }
  return p;
}

MeshSolid RingStack(const std::vector<Ring>& rings) {
  POVSCAN_THROW_UNLESS(rings.size() >= 2, "RingStack", "needs two rings; got ", rings.size());
  const int n = static_cast<int>(rings[0].outline.size());
  MeshSolid m;
  m.source = "ring stack";
  for (size_t k = 0; k < rings.size(); ++k) {
    POVSCAN_THROW_UNLESS(static_cast<int>(rings[k].outline.size()) == n && n >= 3,
                         "RingStack",
                         "ring ",
                         k,
                         " has ",
                         rings[k].outline.size(),
                         " vertices; the first has ",
                         n);
    POVSCAN_THROW_UNLESS(k == 0 || rings[k].z > rings[k - 1].z,
                         "RingStack",
                         "ring heights must increase; ring ",
                         k,
                         " is at ",
                         rings[k].z);
    for (const auto& v : rings[k].outline) m.vertices.emplace_back(v.x(), v.y(), rings[k].z);
  }
  for (int k = 0; k + 1 < static_cast<int>(rings.size()); ++k)
    for (int i = 0; i < n; ++i) {
      const int a0 = k * n + i, a1 = k * n + (i + 1) % n, b0 = a0 + n, b1 = a1 + n;
      m.triangles.emplace_back(a0, a1, b1);
      m.triangles.emplace_back(a0, b1, b0);
    }
  const int top = (static_cast<int>(rings.size()) - 1) * n;
  for (int i = 1; i + 1 < n; ++i) {
    m.triangles.emplace_back(0, i + 1, i);
    m.triangles.emplace_back(top, top + i, top + i + 1);
  }
  return m;
}

std::vector<Vector2d> ProfilePoints(const SideProfile& s) {
  POVSCAN_THROW_UNLESS(s.arc_steps >= 1 && s.arc_steps <= 1000,
                       "ProfilePoints",
                       "arc_steps must lie in [1, 1000]; got ",
                       s.arc_steps);
  const double a = DegToRad(s.draft_deg), r_f = s.foot_fillet_mm, r_t = s.top_fillet_mm;
  std::vector<Vector2d> pts;
  auto add = [&](const Vector2d& p) {
    if (pts.empty() || (p - pts.back()).norm() > 1e-6) pts.push_back(p);
  };
  if (r_f > 0) {  // concave: centre outside the material, tangent to the floor and the side
    const Vector2d c(-r_f * (1 - std::sin(a)) / std::cos(a), r_f);
    for (int i = 0; i <= s.arc_steps; ++i) {
      const double phi = -M_PI / 2 + (M_PI / 2 - a) * i / s.arc_steps;
      add(c + r_f * Vector2d(std::cos(phi), std::sin(phi)));
    }
  } else {
    add({0, 0});
  }
  if (r_t > 0) {  // convex: centre inside, tangent to the side and the top
    const Vector2d c((s.height_mm - r_t) * std::tan(a) + r_t / std::cos(a), s.height_mm - r_t);
    for (int i = 0; i <= s.arc_steps; ++i) {
      const double phi = M_PI - a - (M_PI / 2 - a) * i / s.arc_steps;
      add(c + r_t * Vector2d(std::cos(phi), std::sin(phi)));
    }
  } else {
    add({s.height_mm * std::tan(a), s.height_mm});
  }
  return pts;
}

MeshSolid Boss(const Polygon& footprint, const SideProfile& profile, double floor_z) {
  const std::vector<Vector2d> pts = ProfilePoints(profile);
  std::vector<Ring> rings{{OffsetConvex(footprint, pts.front().x()), floor_z - 1}};
  for (const auto& p : pts) rings.push_back({OffsetConvex(footprint, p.x()), floor_z + p.y()});
  MeshSolid m = RingStack(rings);
  m.source = "boss";
  return m;
}

std::vector<MeshSolid> PocketFrame(const Vector2d& centre,
                                   const Vector2d& inner_half,
                                   double angle_rad,
                                   double thickness_mm,
                                   double depth_mm,
                                   double inner_draft_deg,
                                   double outer_draft_deg,
                                   double floor_z) {
  const double ti = std::tan(DegToRad(inner_draft_deg)), to = std::tan(DegToRad(outer_draft_deg));
  POVSCAN_THROW_UNLESS(thickness_mm - depth_mm * (ti + to) > 0.5,
                       "PocketFrame",
                       "walls ",
                       thickness_mm,
                       " mm thick leave less than 0.5 mm at the top of a ",
                       depth_mm,
                       " mm pocket with these drafts");
  std::vector<MeshSolid> sides;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Rotation2Dd R(angle_rad + k * M_PI / 2);
    const Vector2d u = R * Vector2d(1, 0), t = R * Vector2d(0, 1);
    const double a = inner_half[k % 2], b = inner_half[1 - k % 2];
    auto ring = [&](double z) {  // the side's trapezoid at height z above the floor
      const double ai = a + z * ti, bi = b + z * ti;
      const double A = a + thickness_mm - z * to, B = b + thickness_mm - z * to;
      return Polygon{centre + ai * u - bi * t,
                     centre + A * u - B * t,
                     centre + A * u + B * t,
                     centre + ai * u + bi * t};
    };
    MeshSolid m = RingStack({{ring(-1), floor_z - 1}, {ring(depth_mm), floor_z + depth_mm}});
    m.source = "pocket frame";
    sides.push_back(std::move(m));
  }
  return sides;
}

double SignedVolume(const MeshSolid& mesh) {
  double v = 0;
  for (const auto& t : mesh.triangles)
    v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  return v / 6;
}

bool IsClosedManifold(const MeshSolid& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) ++directed[{t[i], t[(i + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto back = directed.find({edge.second, edge.first});
    if (back == directed.end() || back->second != 1) return false;
  }
  return true;
}

MeshSolid Dome(const Vector2d& centre, double radius, double cap_mm, double floor_z, int sides) {
  POVSCAN_THROW_UNLESS(radius > 0 && cap_mm > 0 && cap_mm <= radius && sides >= 3,
                       "Dome",
                       "needs 0 < cap <= radius and 3 sides or more; got radius ",
                       radius,
                       ", cap ",
                       cap_mm,
                       ", ",
                       sides,
                       " sides");
  // Rings at equal steps of the polar angle from the floor's circle towards the apex; the last
  // is a small flat top. The bottom ring, 1 mm down, keeps the floor's radius.
  const double cz = floor_z + cap_mm - radius;
  const double theta0 = std::acos((radius - cap_mm) / radius);  // the floor circle's polar angle
  const int steps = std::max(3, static_cast<int>(std::ceil(theta0 / DegToRad(6))));
  std::vector<Ring> rings{{RegularPolygon(centre, radius * std::sin(theta0), sides), floor_z - 1}};
  for (int i = 0; i < steps; ++i) {
    const double t = theta0 * (1 - static_cast<double>(i) / steps);
    rings.push_back(
        {RegularPolygon(centre, radius * std::sin(t), sides), cz + radius * std::cos(t)});
  }
  // The top ring 0.01 mm below the apex: the flat top is a cap of the cap, not a plateau.
  const double t_top = std::acos(1 - 0.01 / radius);
  if (t_top < theta0 / steps)
    rings.push_back(
        {RegularPolygon(centre, radius * std::sin(t_top), sides), cz + radius * std::cos(t_top)});
  MeshSolid m = RingStack(rings);
  m.source = "dome";
  return m;
}

}  // namespace povscan::parts
