#include "robot/scan_path.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "robot/scan_size.h"

namespace povscan::robot {

using Eigen::Vector2d;
using Eigen::Vector3d;

const EnumNames<ScanPattern>& ScanPatternNames() {
  static const EnumNames<ScanPattern> names = {{"raster", ScanPattern::kRaster},
                                               {"spiral", ScanPattern::kSpiral},
                                               {"adaptive", ScanPattern::kAdaptive}};
  return names;
}

const EnumNames<PassAxis>& PassAxisNames() {
  static const EnumNames<PassAxis> names = {{"x", PassAxis::kX}, {"y", PassAxis::kY}};
  return names;
}

ScanParams LoadScanParams(const YamlNode& node) {
  ScanParams p;
  YamlMap m(node);
  m.GetEnum("pattern", &p.pattern, ScanPatternNames());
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
  m.Get("transit_speed", &p.transit_speed_mm_s, Positive());
  m.Get("acceleration", &p.acceleration_mm_s2, NonNegative());
  m.Get("frame_rate", &p.frame_rate_hz, Positive());
  m.Get("pass_overlap", &p.pass_overlap, {0, 1, true, false});
  m.GetEnum("pass_direction", &p.pass_direction, PassAxisNames());
  m.Get("turn_round", &p.turn_round);
  if (auto a = m.Maybe("table_angles")) {
    p.table_angles.clear();
    for (const YamlNode& e : a->Elements()) p.table_angles.push_back(e.AsDouble());
    POVSCAN_THROW_UNLESS(!p.table_angles.empty(), a->Source(), "table_angles is empty");
  }
  m.Get("max_frames", &p.max_frames, NonNegative());
  m.Finish();
  p.budget.sources = KeySources(node);
  return p;
}

MotionLimits LimitsOf(const ScanParams& p, const std::optional<RotaryTable>& table) {
  MotionLimits l;
  l.transit_speed_mm_s = p.transit_speed_mm_s > 0 ? p.transit_speed_mm_s : p.speed_mm_s;
  l.acceleration_mm_s2 = p.acceleration_mm_s2;
  if (table) {
    l.table_speed_deg_s = table->speed_deg_s;
    l.table_acceleration_deg_s2 = table->acceleration_deg_s2;
  }
  return l;
}

double Trapezoid::Duration() const {
  if (length <= 0) return 0;
  if (a <= 0) return length / v;
  const double d_ramp = v * v / (2 * a);
  if (length >= 2 * d_ramp) return 2 * v / a + (length - 2 * d_ramp) / v;
  return 2 * std::sqrt(length / a);
}

double Trapezoid::DistanceAt(double t) const {
  const double T = Duration();
  if (t <= 0 || T <= 0) return 0;
  if (t >= T) return length;
  if (a <= 0) return v * t;
  const double v_peak = std::min(v, std::sqrt(a * length));
  const double t_ramp = v_peak / a;
  if (t < t_ramp) return 0.5 * a * t * t;
  if (t > T - t_ramp) {
    const double r = T - t;
    return length - 0.5 * a * r * r;
  }
  return 0.5 * a * t_ramp * t_ramp + v_peak * (t - t_ramp);
}

RigidTransform ProbePoseAlong(const Vector2d& p,
                              const Vector2d& motion,
                              double z,
                              double tilt_deg) {
  const Vector3d y = Vector3d(motion.x(), motion.y(), 0).normalized();
  const Vector3d zp(0, 0, -1);
  const Vector3d x = y.cross(zp);
  RigidTransform X = RigidTransform::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = zp;
  if (tilt_deg != 0)
    X.linear() = X.linear() * Eigen::AngleAxisd(tilt_deg * M_PI / 180, Vector3d::UnitY()).matrix();
  X.translation() = Vector3d(p.x(), p.y(), z);
  return X;
}

Vector2d Heading(const PassSpec& p) {
  const Vector2d d = (p.b - p.a).normalized();
  return p.facing_back ? Vector2d(-d) : d;
}

PassSpec Reversed(const PassSpec& p, bool turn_round) {
  PassSpec r = p;
  std::swap(r.a, r.b);
  if (turn_round)
    r.tilt_deg = -p.tilt_deg;
  else
    r.facing_back = !p.facing_back;
  return r;
}

RigidTransform PassPose(const PassSpec& p, bool at_end) {
  return ProbePoseAlong(at_end ? p.b : p.a, Heading(p), p.z_mm, p.tilt_deg);
}

namespace {

// The path parameter between two poses: the larger of the distance and the turn's angle times
// `radius` (speed / rotation speed), so that neither limit is exceeded.
double Span(const RigidTransform& a, const RigidTransform& b, double rotation_radius) {
  const double d = (b.translation() - a.translation()).norm();
  const double angle = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
  return std::max(d, angle * rotation_radius);
}

double RotationRadius(double speed, const MotionLimits& l) {
  return speed / (l.rotation_speed_deg_s * M_PI / 180);
}

// The polyline segment of a move at time t, and the path parameter there.
size_t SegmentAt(const Move& m, double t, double* d_out = nullptr) {
  const double d = m.profile.DistanceAt(t - m.t0);
  if (d_out) *d_out = d;
  const size_t i = std::upper_bound(m.s.begin(), m.s.end(), d) - m.s.begin();
  return std::clamp<size_t>(i, 1, m.s.size() - 1) - 1;
}

RigidTransform PoseOnMove(const Move& m, double t) {
  if (m.waypoints.size() == 1) return m.waypoints[0];
  double d = 0;
  const size_t i = SegmentAt(m, t, &d);
  const double len = m.s[i + 1] - m.s[i];
  const double u = len > 0 ? std::clamp((d - m.s[i]) / len, 0.0, 1.0) : 1.0;
  const RigidTransform &A = m.waypoints[i], &B = m.waypoints[i + 1];
  RigidTransform X = RigidTransform::Identity();
  X.translation() = (1 - u) * A.translation() + u * B.translation();
  X.linear() = Eigen::Quaterniond(A.linear())
                   .slerp(u, Eigen::Quaterniond(B.linear()))
                   .normalized()
                   .toRotationMatrix();
  return X;
}

// Appends moves to a plan, keeping the probe's pose, the table angle and the clock.
class Builder {
 public:
  // Stops triggering (and Full() turns true) at `max_frames` frames when that is > 0.
  Builder(ScanPlan* plan, const MotionLimits& limits, int max_frames = 0)
      : plan_(plan), lim_(limits), max_frames_(max_frames) {}

  // True once max_frames frames are planned: the caller plans no further moves.
  bool Full() const {
    return max_frames_ > 0 && static_cast<int>(plan_->frames.size()) >= max_frames_;
  }

  // A capturing polyline (its first waypoint is reached by a transit move first).
  void Polyline(const std::vector<RigidTransform>& wp,
                const std::vector<char>& capture,
                const std::vector<int>& pass,
                double speed,
                double rate,
                double table_deg,
                int stage) {
    if (!started_) {
      current_ = wp.front();
      table_deg_ = table_deg;
      started_ = true;
    }
    TurnTable(table_deg);
    Transit(wp.front());
    Move m;
    m.waypoints = wp;
    m.capture = capture;
    m.pass = pass;
    m.frame_rate_hz = rate;
    m.stage = stage;
    Append(std::move(m), speed, lim_.acceleration_mm_s2);
    Trigger(plan_->moves.back());
  }

 private:
  void Transit(const RigidTransform& to) {
    if (Span(current_, to, 1.0) < 1e-9) return;
    Move m;
    m.waypoints = {current_, to};
    m.capture = {0};
    m.pass = {-1};
    Append(std::move(m), lim_.transit_speed_mm_s, lim_.acceleration_mm_s2);
  }

  void TurnTable(double deg) {
    if (std::abs(deg - table_deg_) < 1e-12) return;
    Move m;
    m.waypoints = {current_};
    m.s = {0};
    m.t0 = clock_;
    m.profile = {
        std::abs(deg - table_deg_), lim_.table_speed_deg_s, lim_.table_acceleration_deg_s2};
    m.t1 = clock_ + m.profile.Duration();
    m.table_deg0 = table_deg_;
    m.table_deg1 = deg;
    clock_ = m.t1;
    table_deg_ = deg;
    plan_->moves.push_back(std::move(m));
  }

  void Append(Move m, double speed, double accel) {
    const double radius = RotationRadius(speed, lim_);
    m.s = {0};
    for (size_t i = 1; i < m.waypoints.size(); ++i) {
      m.s.push_back(m.s.back() + Span(m.waypoints[i - 1], m.waypoints[i], radius));
      m.length_mm += (m.waypoints[i].translation() - m.waypoints[i - 1].translation()).norm();
    }
    m.profile = {m.s.back(), speed, accel};
    m.t0 = clock_;
    m.t1 = clock_ + m.profile.Duration();
    m.table_deg0 = m.table_deg1 = table_deg_;
    clock_ = m.t1;
    current_ = m.waypoints.back();
    plan_->path_length_mm += m.length_mm;
    plan_->moves.push_back(std::move(m));
  }

  void Trigger(const Move& m) {
    const RigidTransform X_TW =
        plan_->table ? plan_->table->X_WT(m.table_deg0).inverse() : RigidTransform::Identity();
    for (int k = 0; !Full(); ++k) {
      const double t = m.t0 + k / m.frame_rate_hz;
      if (t > m.t1 + 1e-9) break;
      const size_t seg = SegmentAt(m, t);
      if (!m.capture[seg]) continue;
      ScanFrame f;
      f.index = static_cast<int>(plan_->frames.size());
      f.time_s = t;
      f.pass = m.pass[seg];
      f.table_deg = m.table_deg0;
      f.X_WP = PoseOnMove(m, t);
      f.X_TP = X_TW * f.X_WP;
      plan_->frames.push_back(f);
    }
  }

 public:
  double clock() const { return clock_; }

 private:
  ScanPlan* plan_;
  MotionLimits lim_;
  int max_frames_{0};
  RigidTransform current_{RigidTransform::Identity()};
  double table_deg_{0};
  double clock_{0};
  bool started_{false};
};

void AddPass(Builder* b, const PassSpec& p, int index) {
  b->Polyline({PassPose(p, false), PassPose(p, true)},
              {1},
              {index},
              p.speed_mm_s,
              p.frame_rate_hz,
              p.table_deg,
              p.stage);
}

void Finish(const Builder& b, ScanPlan* plan) { plan->scan_time_s = b.clock(); }

}  // namespace

double TransitDuration(const RigidTransform& from,
                       const RigidTransform& to,
                       const MotionLimits& l) {
  const double v = l.transit_speed_mm_s;
  return Trapezoid{Span(from, to, RotationRadius(v, l)), v, l.acceleration_mm_s2}.Duration();
}

std::vector<PassSpec> RasterPasses(const ScanParams& p, double z, double line_width_mm) {
  POVSCAN_THROW_UNLESS(line_width_mm > 0, "scan", "line width must be positive");
  const double spacing = (1 - p.pass_overlap) * line_width_mm;
  const int along = AxisIndex(p.pass_direction), across = 1 - along;
  const double extent = p.region_max[across] - p.region_min[across];
  const double centre = 0.5 * (p.region_max[across] + p.region_min[across]);
  const int n = extent <= line_width_mm
                    ? 1
                    : 1 + static_cast<int>(std::ceil((extent - line_width_mm) / spacing - 1e-9));
  std::vector<PassSpec> out;
  for (size_t k = 0; k < p.table_angles.size(); ++k) {
    std::vector<PassSpec> one;
    for (int i = 0; i < n; ++i) {
      PassSpec s;
      const double c = centre + spacing * (i - 0.5 * (n - 1));
      s.a[across] = s.b[across] = c;
      s.a[along] = p.region_min[along];
      s.b[along] = p.region_max[along];
      s.z_mm = z;
      s.table_deg = p.table_angles[k];
      s.speed_mm_s = p.speed_mm_s;
      s.frame_rate_hz = p.frame_rate_hz;
      one.push_back(i % 2 == 0 ? s : Reversed(s, p.turn_round));
    }
    // Every other table angle runs the raster backwards, so the probe need not fly back.
    if (k % 2 == 1) {
      std::reverse(one.begin(), one.end());
      for (auto& s : one) s = Reversed(s, p.turn_round);
    }
    out.insert(out.end(), one.begin(), one.end());
  }
  return out;
}

ScanPlan PlanPasses(const std::vector<PassSpec>& passes,
                    const MotionLimits& limits,
                    const std::optional<RotaryTable>& table,
                    const WorkBudget& budget,
                    int max_frames) {
  CheckPassesSize(passes, limits, table, budget);
  ScanPlan plan;
  plan.table = table;
  plan.pass_specs = passes;
  Builder b(&plan, limits, max_frames);
  for (size_t i = 0; i < passes.size() && !b.Full(); ++i) {
    POVSCAN_THROW_UNLESS((passes[i].b - passes[i].a).norm() > 0,
                         Str("pass ", i),
                         "start and end coincide at [",
                         passes[i].a.transpose(),
                         "]");
    POVSCAN_THROW_UNLESS(table || passes[i].table_deg == 0,
                         Str("pass ", i),
                         "table angle ",
                         passes[i].table_deg,
                         " deg but the scene has no rotary table");
    AddPass(&b, passes[i], static_cast<int>(i));
  }
  plan.passes = static_cast<int>(passes.size());
  Finish(b, &plan);
  return plan;
}

ScanPlan PlanScan(const ScanParams& p,
                  double z_top,
                  double line_width_mm,
                  const std::optional<RotaryTable>& table) {
  POVSCAN_THROW_UNLESS(line_width_mm > 0, "scan", "line width must be positive");
  POVSCAN_THROW_UNLESS(table || (p.table_angles.size() == 1 && p.table_angles[0] == 0),
                       "scan.table_angles",
                       "table angles are set but the scene has no `table:`");
  CheckScanSize(p, line_width_mm, table);
  const double spacing = (1 - p.pass_overlap) * line_width_mm;
  const double z = z_top + p.standoff_mm;
  ScanPlan plan;
  if (p.pattern == ScanPattern::kSpiral) {
    plan.table = table;
    Builder b(&plan, LimitsOf(p, table), p.max_frames);
    // Archimedean spiral r = spacing * phi / (2 pi) about the region's centre, out to the corner,
    // one continuous move per table angle.
    const Vector2d c = 0.5 * (p.region_min + p.region_max);
    const double r_max = 0.5 * (p.region_max - p.region_min).norm();
    const double k = spacing / (2 * M_PI);
    const double step = p.speed_mm_s / p.frame_rate_hz;
    // From the centre outwards until the line's inner end has passed the region's corner: the
    // turns' annuli (one line wide, `spacing` apart) then cover every point of the region.
    const double phi0 = 1e-3;
    int turn_base = 0, turns = 0;
    for (double angle : p.table_angles) {
      if (b.Full()) break;  // max_frames reached: the other angles are not planned
      double phi = phi0;
      Vector2d prev = c + k * phi * Vector2d(std::cos(phi), std::sin(phi));
      std::vector<Vector2d> pts{prev};
      std::vector<char> cap;
      std::vector<int> pass;
      while (k * phi - 0.5 * line_width_mm <= r_max) {
        const double r = k * phi;
        phi += std::min(0.01, 0.25 * step / std::hypot(r, k));
        const Vector2d q = c + k * phi * Vector2d(std::cos(phi), std::sin(phi));
        // Only capture where the line can still touch the region.
        const Vector2d mid = 0.5 * (prev + q);
        cap.push_back((mid.array() >= (p.region_min.array() - 0.5 * line_width_mm)).all() &&
                      (mid.array() <= (p.region_max.array() + 0.5 * line_width_mm)).all());
        pass.push_back(turn_base + static_cast<int>((phi - phi0) / (2 * M_PI)));
        pts.push_back(q);
        prev = q;
      }
      std::vector<RigidTransform> wp;
      for (size_t i = 0; i < pts.size(); ++i) {
        const Vector2d dir = i + 1 < pts.size() ? pts[i + 1] - pts[i] : pts[i] - pts[i - 1];
        wp.push_back(ProbePoseAlong(pts[i], dir, z));
      }
      b.Polyline(wp, cap, pass, p.speed_mm_s, p.frame_rate_hz, angle, 0);
      turn_base = pass.back() + 1;
      turns = pass.back() + 1 - pass.front();
    }
    plan.passes = turns * static_cast<int>(p.table_angles.size());  // every angle's spiral
    Finish(b, &plan);
  } else {
    plan = PlanPasses(
        RasterPasses(p, z, line_width_mm), LimitsOf(p, table), table, p.budget, p.max_frames);
  }
  plan.line_width_mm = line_width_mm;
  plan.pass_spacing_mm = spacing;
  plan.probe_z_mm = z;
  return plan;
}

void TruncatePlan(int max_frames, ScanPlan* plan) {
  if (max_frames <= 0 || static_cast<int>(plan->frames.size()) <= max_frames) return;
  plan->frames.resize(max_frames);
  const ScanFrame& last = plan->frames.back();
  // Up to the move that triggered the last frame: the last capturing move over its pass that
  // starts by then (a frame at a pass's very start or end belongs to that pass, not the transit).
  size_t keep = 1;
  for (size_t i = 0; i < plan->moves.size() && plan->moves[i].t0 <= last.time_s + 1e-9; ++i) {
    const Move& m = plan->moves[i];
    for (size_t k = 0; k < m.capture.size(); ++k)
      if (m.capture[k] && m.pass[k] == last.pass) keep = i + 1;
  }
  plan->moves.resize(keep);
  plan->path_length_mm = 0;
  for (const Move& m : plan->moves) plan->path_length_mm += m.length_mm;
  plan->scan_time_s = plan->moves.back().t1;
}

RigidTransform PoseAt(const ScanPlan& plan, double t) {
  POVSCAN_THROW_UNLESS(!plan.moves.empty(), "scan", "the plan has no path");
  auto it = std::upper_bound(
      plan.moves.begin(), plan.moves.end(), t, [](double tt, const Move& m) { return tt < m.t1; });
  if (it == plan.moves.end()) return plan.moves.back().waypoints.back();
  return PoseOnMove(*it, t);
}

double TableAt(const ScanPlan& plan, double t) {
  POVSCAN_THROW_UNLESS(!plan.moves.empty(), "scan", "the plan has no path");
  auto it = std::upper_bound(
      plan.moves.begin(), plan.moves.end(), t, [](double tt, const Move& m) { return tt < m.t1; });
  if (it == plan.moves.end()) return plan.moves.back().table_deg1;
  const Move& m = *it;
  if (m.table_deg0 == m.table_deg1 || m.profile.length <= 0) return m.table_deg0;
  const double u = m.profile.DistanceAt(t - m.t0) / m.profile.length;
  return m.table_deg0 + u * (m.table_deg1 - m.table_deg0);
}

}  // namespace povscan::robot
