#include "robot/scan_path.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::robot {

using Eigen::Vector2d;
using Eigen::Vector3d;

ScanParams LoadScanParams(const YamlNode& node) {
  ScanParams p;
  YamlMap m(node);
  m.GetChoice("pattern", &p.pattern, {"raster", "spiral"});
  const YamlNode region = m.Need("region");
  {
    YamlMap r(region);
    r.Require("min", &p.region_min);
    r.Require("max", &p.region_max);
    r.Finish();
    POVSCAN_THROW_UNLESS((p.region_max.array() > p.region_min.array()).all(),
                         region.Source(),
                         "region max [",
                         p.region_max.transpose(),
                         "] must exceed min [",
                         p.region_min.transpose(),
                         "] in x and y");
  }
  m.Require("standoff", &p.standoff_mm, Positive());
  m.Get("speed", &p.speed_mm_s, Positive());
  m.Get("frame_rate", &p.frame_rate_hz, Positive());
  m.Get("pass_overlap", &p.pass_overlap, {0, 1, true, false});
  m.GetChoice("pass_direction", &p.pass_direction, {"x", "y"});
  m.Get("max_frames", &p.max_frames, NonNegative());
  m.Finish();
  return p;
}

RigidTransform ProbePoseAlong(const Vector2d& p, const Vector2d& motion, double z) {
  const Vector3d y(motion.x(), motion.y(), 0);
  const Vector3d zp(0, 0, -1);
  const Vector3d x = y.cross(zp);
  RigidTransform X = RigidTransform::Identity();
  X.linear().col(0) = x.normalized();
  X.linear().col(1) = y.normalized();
  X.linear().col(2) = zp;
  X.translation() = Vector3d(p.x(), p.y(), z);
  return X;
}

namespace {

struct Sampler {
  double step;       // mm between frames
  double next_s{0};  // arc length of the next trigger
  double s{0};       // arc length travelled
  double speed;
  ScanPlan* plan;
  // Samples a straight segment a->b (frames only if `capture`).
  void Segment(const Vector2d& a, const Vector2d& b, double z, int pass, bool capture) {
    const double len = (b - a).norm();
    if (len <= 0) return;
    const Vector2d dir = (b - a) / len;
    PathSegment seg;
    seg.t0 = s / speed;
    seg.t1 = (s + len) / speed;
    seg.X_start = ProbePoseAlong(a, dir, z);
    seg.X_end = ProbePoseAlong(b, dir, z);
    seg.capture = capture;
    plan->segments.push_back(seg);
    if (capture) {
      if (next_s < s) next_s = s;
      while (next_s <= s + len + 1e-9) {
        ScanFrame f;
        f.index = static_cast<int>(plan->frames.size());
        f.time_s = next_s / speed;
        f.pass = pass;
        f.X_WP = ProbePoseAlong(a + (next_s - s) * dir, dir, z);
        plan->frames.push_back(f);
        next_s += step;
      }
    }
    s += len;
  }
};

}  // namespace

ScanPlan PlanScan(const ScanParams& p, double z_top, double line_width_mm) {
  POVSCAN_THROW_UNLESS(line_width_mm > 0, "scan", "line width must be positive");
  ScanPlan plan;
  plan.line_width_mm = line_width_mm;
  plan.pass_spacing_mm = (1 - p.pass_overlap) * line_width_mm;
  plan.probe_z_mm = z_top + p.standoff_mm;
  const double z = plan.probe_z_mm;
  Sampler smp{p.speed_mm_s / p.frame_rate_hz, 0, 0, p.speed_mm_s, &plan};
  if (p.pattern == "raster") {
    const int along = p.pass_direction == "y" ? 1 : 0, across = 1 - along;
    const double extent = p.region_max[across] - p.region_min[across];
    const double centre = 0.5 * (p.region_max[across] + p.region_min[across]);
    const int n = extent <= line_width_mm
                      ? 1
                      : 1 + static_cast<int>(
                                std::ceil((extent - line_width_mm) / plan.pass_spacing_mm - 1e-9));
    plan.passes = n;
    Vector2d prev_end;
    for (int i = 0; i < n; ++i) {
      const double c = centre + plan.pass_spacing_mm * (i - 0.5 * (n - 1));
      Vector2d a, b;
      a[across] = b[across] = c;
      a[along] = (i % 2 == 0) ? p.region_min[along] : p.region_max[along];
      b[along] = (i % 2 == 0) ? p.region_max[along] : p.region_min[along];
      if (i > 0) {
        smp.Segment(prev_end, a, z, i, false);
        // The arm turns the probe round while it moves across: from the last pass's orientation
        // to the next one's.
        PathSegment& t = plan.segments.back();
        t.X_start.linear() = plan.segments[plan.segments.size() - 2].X_end.linear();
        t.X_end.linear() = ProbePoseAlong(a, (b - a).normalized(), z).linear();
      }
      smp.Segment(a, b, z, i, true);
      prev_end = b;
    }
  } else {
    // Archimedean spiral r = spacing * phi / (2 pi) about the region's centre, out to the corner.
    const Vector2d c = 0.5 * (p.region_min + p.region_max);
    const double r_max = 0.5 * (p.region_max - p.region_min).norm();
    const double k = plan.pass_spacing_mm / (2 * M_PI);
    double phi = 0.5 * line_width_mm / k;  // start where the line just covers the centre
    Vector2d prev = c + k * phi * Vector2d(std::cos(phi), std::sin(phi));
    const double dphi_max = 0.01;
    while (k * phi <= r_max) {
      const double r = k * phi;
      const double dphi = std::min(dphi_max, 0.25 * smp.step / std::hypot(r, k));
      phi += dphi;
      const Vector2d q = c + k * phi * Vector2d(std::cos(phi), std::sin(phi));
      // Only capture where the line can still touch the region.
      const Vector2d mid = 0.5 * (prev + q);
      const bool inside = (mid.array() >= (p.region_min.array() - 0.5 * line_width_mm)).all() &&
                          (mid.array() <= (p.region_max.array() + 0.5 * line_width_mm)).all();
      smp.Segment(prev, q, z, static_cast<int>(phi / (2 * M_PI)), inside);
      prev = q;
    }
    plan.passes = static_cast<int>(phi / (2 * M_PI)) -
                  static_cast<int>(0.5 * line_width_mm / k / (2 * M_PI)) + 1;
  }
  plan.path_length_mm = smp.s;
  plan.scan_time_s = smp.s / p.speed_mm_s;
  if (p.max_frames > 0 && static_cast<int>(plan.frames.size()) > p.max_frames)
    plan.frames.resize(p.max_frames);
  return plan;
}

RigidTransform PoseAt(const ScanPlan& plan, double t) {
  POVSCAN_THROW_UNLESS(!plan.segments.empty(), "scan", "the plan has no path");
  auto it = std::upper_bound(
      plan.segments.begin(), plan.segments.end(), t, [](double tt, const PathSegment& s) {
        return tt < s.t1;
      });
  if (it == plan.segments.end()) return plan.segments.back().X_end;
  const PathSegment& s = *it;
  const double u = std::clamp((t - s.t0) / (s.t1 - s.t0), 0.0, 1.0);
  RigidTransform X = RigidTransform::Identity();
  X.translation() = (1 - u) * s.X_start.translation() + u * s.X_end.translation();
  X.linear() = Eigen::Quaterniond(s.X_start.linear())
                   .slerp(u, Eigen::Quaterniond(s.X_end.linear()))
                   .toRotationMatrix();
  return X;
}

}  // namespace povscan::robot
