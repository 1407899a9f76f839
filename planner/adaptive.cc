#include "planner/adaptive.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <thread>
#include <tuple>

#include "core/error.h"
#include "planner/adaptive_size.h"
#include "planner/pass_window.h"

namespace povscan::planner {

using Eigen::Vector2d;
using Eigen::Vector3d;

AdaptiveParams LoadAdaptiveParams(const YamlNode& node) {
  AdaptiveParams p;
  YamlMap m(node);
  m.Get("stage1_speed", &p.stage1_speed_mm_s, Positive());
  m.Get("stage1_frame_rate", &p.stage1_frame_rate_hz, Positive());
  m.Get("stage1_standoff", &p.stage1_standoff_mm, NonNegative());
  m.Get("stage2_speed", &p.stage2_speed_mm_s, NonNegative());
  m.Get("stage2_frame_rate", &p.stage2_frame_rate_hz, NonNegative());
  m.Get("cell_mm", &p.cell_mm, Positive());
  m.Get("max_tilt_deg", &p.max_tilt_deg, Between(0, 60));
  m.Get("tilt_step_deg", &p.tilt_step_deg, Positive());
  if (auto s = m.Maybe("standoffs")) {
    for (const YamlNode& e : s->Elements()) {
      const double v = e.AsDouble();
      POVSCAN_THROW_UNLESS(v > 0, e.Source(), "standoff must be positive, got ", v);
      p.standoffs.push_back(v);
    }
  }
  m.Get("offset_step_mm", &p.offset_step_mm, Positive());
  m.Get("target_fraction", &p.target_fraction, {0, 1, false, true});
  m.Get("redundancy_cell_mm", &p.redundancy_cell_mm, Positive());
  m.Get("min_hole_cells", &p.min_hole_cells, {1, 1e9});
  m.Get("transit_overhead_s", &p.transit_overhead_s, NonNegative());
  m.Get("window_margin_mm", &p.window_margin_mm, NonNegative());
  m.Get("repair_rounds", &p.repair_rounds, {0, 5});
  m.GetEnum("pass_timing", &p.pass_timing, PassTimingNames());
  m.GetEnum("stage1_direction", &p.stage1_direction, Stage1DirectionNames());
  m.GetEnum("stage2_directions", &p.stage2_directions, Stage2DirectionsNames());
  m.GetEnum("plan_choice", &p.plan_choice, PlanChoiceNames());
  m.GetEnum("stage2_model", &p.stage2_model, Stage2ModelNames());
  m.Finish();
  return p;
}

const EnumNames<Stage1Direction>& Stage1DirectionNames() {
  static const EnumNames<Stage1Direction> names = {{"auto", Stage1Direction::kAuto},
                                                   {"scan", Stage1Direction::kScan},
                                                   {"x", Stage1Direction::kX},
                                                   {"y", Stage1Direction::kY}};
  return names;
}

const EnumNames<PassTiming>& PassTimingNames() {
  static const EnumNames<PassTiming> names = {{"window", PassTiming::kWindow},
                                              {"fixed", PassTiming::kFixed}};
  return names;
}

const EnumNames<PlanChoice>& PlanChoiceNames() {
  static const EnumNames<PlanChoice> names = {{"cost", PlanChoice::kCost},
                                              {"two_stage", PlanChoice::kTwoStage}};
  return names;
}

const EnumNames<Stage2Directions>& Stage2DirectionsNames() {
  static const EnumNames<Stage2Directions> names = {{"both", Stage2Directions::kBoth},
                                                    {"scan", Stage2Directions::kScan}};
  return names;
}

int AlongAxis(const PlanningContext& c) { return robot::AxisIndex(c.scan.pass_direction); }

Vector3d AcrossUnit(const PlanningContext& c) {
  return AlongAxis(c) == 1 ? Vector3d::UnitX() : Vector3d::UnitY();
}

PlanningContext WithPassAxis(const PlanningContext& c, int along) {
  PlanningContext out = c;
  out.scan.pass_direction = along == 1 ? robot::PassAxis::kY : robot::PassAxis::kX;
  return out;
}

int Stage1Axis(const PlanningContext& c) {
  switch (c.params.stage1_direction) {
    case Stage1Direction::kX:
      return 0;
    case Stage1Direction::kY:
      return 1;
    case Stage1Direction::kScan:
      return AlongAxis(c);
    case Stage1Direction::kAuto:
      break;
  }
  const Vector2d size = c.scan.region_max - c.scan.region_min;
  if (std::abs(size.x() - size.y()) < 1e-9) return AlongAxis(c);
  return size.x() > size.y() ? 0 : 1;
}

std::vector<int> CandidateAxes(const PlanningContext& c) {
  if (c.params.stage2_directions == Stage2Directions::kScan) return {AlongAxis(c)};
  return {AlongAxis(c), 1 - AlongAxis(c)};
}

PlanningContext MakeContext(const Probe& probe,
                            const robot::ScanParams& scan,
                            const AdaptiveParams& params,
                            double z_top,
                            double z_low,
                            double tolerance_mm) {
  PlanningContext c;
  c.probe = &probe;
  c.tolerance_mm = tolerance_mm;
  c.fov = MakeFovTrapezoid(probe);
  c.scan = scan;
  c.params = params;
  if (c.params.stage2_speed_mm_s <= 0) c.params.stage2_speed_mm_s = scan.speed_mm_s;
  if (c.params.stage2_frame_rate_hz <= 0) c.params.stage2_frame_rate_hz = scan.frame_rate_hz;
  const double span = z_top - z_low;
  if (c.params.stage1_standoff_mm <= 0)
    c.params.stage1_standoff_mm =
        std::max(scan.standoff_mm, std::min(c.fov.far_mm, c.fov.far_mm - span - 5));
  if (c.params.standoffs.empty()) {
    c.params.standoffs = {scan.standoff_mm};
    if (c.params.stage1_standoff_mm > scan.standoff_mm + 1)
      for (double v :
           {0.5 * (scan.standoff_mm + c.params.stage1_standoff_mm), c.params.stage1_standoff_mm})
        c.params.standoffs.push_back(v);
    // The widest line on the part's top, its lower surfaces out of range: for the top alone.
    const double widest = c.fov.far_mm - 5;
    if (widest > c.params.standoffs.back() + 1) c.params.standoffs.push_back(widest);
  }
  std::vector<double> all = c.params.standoffs;
  all.push_back(c.params.stage1_standoff_mm);
  for (double s : all)
    POVSCAN_THROW_UNLESS(s >= c.fov.near_mm && s <= c.fov.far_mm,
                         "adaptive.standoffs",
                         "standoff ",
                         s,
                         " mm is outside the probe's range [",
                         c.fov.near_mm,
                         ", ",
                         c.fov.far_mm,
                         "]");
  CheckGridSize(scan, params.cell_mm, "adaptive.cell_mm");
  c.grid = Grid::Over(scan.region_min, scan.region_max, {params.cell_mm, params.cell_mm});
  c.z_top = z_top;
  c.z_low = z_low;
  return c;
}

Grid Stage1Grid(const PlanningContext& ctx) {
  const double spacing = ctx.params.stage1_speed_mm_s / ctx.params.stage1_frame_rate_hz;
  Vector2d cell = Vector2d::Constant(ctx.params.cell_mm);
  cell[AlongAxis(ctx)] = std::max(ctx.params.cell_mm, std::ceil(spacing) + 1);
  return Grid::Over(ctx.scan.region_min, ctx.scan.region_max, cell);
}

robot::PassSpec AimedPass(const PlanningContext& ctx,
                          double aim,
                          double standoff,
                          double lean_deg,
                          bool forward,
                          double speed,
                          double rate,
                          int stage) {
  const int along = AlongAxis(ctx), across = 1 - along;
  const Vector3d a = AcrossUnit(ctx);
  const double lean = lean_deg * M_PI / 180;
  robot::PassSpec p;
  p.a[along] = ctx.scan.region_min[along];
  p.b[along] = ctx.scan.region_max[along];
  p.a[across] = p.b[across] = aim - standoff * std::sin(lean);
  p.z_mm = ctx.z_top + standoff * std::cos(lean);
  // z_P leans towards +a by `lean`; in the probe's own terms that is a tilt towards x_P, where
  // x_P = y_P x z_P = heading x (-z).
  Vector3d heading = Vector3d::Zero();
  heading[along] = 1;
  const Vector3d x_P = heading.cross(Vector3d(0, 0, -1));
  p.tilt_deg = lean_deg * x_P.dot(a);
  p.speed_mm_s = speed;
  p.frame_rate_hz = rate;
  p.stage = stage;
  return forward ? p : robot::Reversed(p, ctx.scan.turn_round);
}

std::vector<RigidTransform> PassPoses(const PlanningContext& ctx, const robot::PassSpec& pass) {
  const Vector2d d = pass.b - pass.a;
  const double len = d.norm();
  const Vector2d dir = d / len, heading = robot::Heading(pass);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / ctx.grid.MinCell())));
  std::vector<RigidTransform> poses;
  for (int s = 0; s <= steps; ++s)
    poses.push_back(
        robot::ProbePoseAlong(pass.a + (len * s / steps) * dir, heading, pass.z_mm, pass.tilt_deg));
  return poses;
}

Prediction PredictPass(const RayCaster& model,
                       const PlanningContext& ctx,
                       const robot::PassSpec& pass,
                       int rays,
                       bool keep_points) {
  return PredictPoses(model, ctx, PassPoses(ctx, pass), rays, keep_points);
}

namespace {

// Whether a camera of the probe at pose X sees the hit: in front of its surface, nothing between.
bool CameraSees(const RayCaster& model,
                const Probe& probe,
                const RigidTransform& X,
                const RayHit& hit) {
  for (const auto& c : probe.cameras) {
    const Vector3d C = X * c.X_PC.translation();
    if ((C - hit.p_W).dot(hit.n_W) > 0 && model.SegmentClear(C, hit.p_W, 1e-3)) return true;
  }
  return false;
}

}  // namespace

Prediction PredictPoses(const RayCaster& model,
                        const PlanningContext& ctx,
                        const std::vector<RigidTransform>& poses,
                        int rays,
                        bool keep_points) {
  Prediction out;
  const Probe& probe = *ctx.probe;
  // Only the part of the fan the trapezoid can contain (seen from O it is widest at one of its
  // ends), with rays close enough that neighbouring hits are less than a cell apart at far range.
  const FovTrapezoid& t = ctx.fov;
  const double fan = std::min(
      probe.laser.fan_half_angle_deg * M_PI / 180,
      std::max(std::atan2(t.half_near_mm, t.near_mm), std::atan2(t.half_far_mm, t.far_mm)) + 1e-3);
  if (rays <= 0)
    rays = std::max(
        8, static_cast<int>(std::ceil(2 * t.far_mm * std::tan(fan) / (0.7 * ctx.grid.MinCell()))));
  const double cos_max = std::cos(ctx.max_incidence_deg * M_PI / 180);
  const Vector3d a = AcrossUnit(ctx);
  const Vector3d down(0, 0, -1);
  const double top_tol = 0.5 * ctx.grid.MinCell();
  std::vector<Vector3d> rays_P(rays);  // the fan in P, the same at every pose
  std::vector<double> t_far(rays);     // where each ray leaves the depth range (1 um spare)
  for (int r = 0; r < rays; ++r) {
    const double phi = -fan + 2 * fan * r / (rays - 1);
    rays_P[r] = Vector3d(std::sin(phi), 0, std::cos(phi));
    t_far[r] = (t.far_mm + 1e-3) / std::cos(phi);
  }
  // The cells counted so far. Without points to keep, a hit that could change nothing (its cell
  // counted, its depth inside the range and its across coordinate inside what is known) is not
  // tested for visibility: the prediction is the same, for a fraction of the ray casts.
  std::vector<char> counted(keep_points ? 0 : ctx.grid.Size(), 0);
  auto changes_nothing = [&](int k, double across, double depth) {
    return !keep_points && across <= out.max_across &&
           (k < 0 || (counted[k] && depth >= out.depth_min && depth <= out.depth_max));
  };
  for (size_t pose = 0; pose < poses.size(); ++pose) {
    const RigidTransform& X = poses[pose];
    const Vector3d O = X.translation();
    const RigidTransform X_PW = X.inverse();
    for (int r = 0; r < rays; ++r) {
      const Vector3d ray = X.linear() * rays_P[r];
      const auto hit = model.Cast(O, ray, 0, t_far[r]);  // a hit beyond is outside the trapezoid
      if (!hit) continue;
      const Vector3d p_P = X_PW * hit->p_W;
      if (!ctx.fov.Contains({p_P.x(), -p_P.z()})) continue;
      if (-ray.dot(hit->n_W) < cos_max) continue;
      const int k = ctx.grid.IndexOf(hit->p_W.x(), hit->p_W.y());
      const double across = hit->p_W.dot(a);
      if (changes_nothing(k, across, p_P.z())) continue;
      // Only a hit on the top surface z = f(x, y) counts for its cell (not a wall's face below
      // it): that surface is what coverage samples.
      const auto top = model.Cast(Vector3d(hit->p_W.x(), hit->p_W.y(), O.z() + 1e3), down);
      if (!top || top->p_W.z() - hit->p_W.z() > top_tol) continue;
      if (!CameraSees(model, probe, X, *hit)) continue;
      out.max_across = std::max(out.max_across, across);  // beyond the region too
      if (k < 0) continue;
      out.cells.push_back(k);
      if (!keep_points) counted[k] = 1;
      out.depth_min = std::min(out.depth_min, p_P.z());
      out.depth_max = std::max(out.depth_max, p_P.z());
      if (keep_points) {
        out.points.push_back(hit->p_W);
        out.point_at.emplace_back(static_cast<int>(pose), r);
      }
    }
  }
  std::sort(out.cells.begin(), out.cells.end());
  out.cells.erase(std::unique(out.cells.begin(), out.cells.end()), out.cells.end());
  return out;
}

std::optional<robot::PassSpec> Stage1Pass(const PlanningContext& ctx,
                                          int index,
                                          std::optional<double> last_detected,
                                          double previous_centre) {
  const int across = 1 - AlongAxis(ctx);
  const double lo = ctx.scan.region_min[across], hi = ctx.scan.region_max[across];
  const FovTrapezoid top = ctx.fov.CutAbove(ctx.params.stage1_standoff_mm);
  const double half = top.half_near_mm;
  double c;
  if (index == 0) {
    c = lo + half;  // the first trapezoid's upper-left corner at the region's start
  } else {
    if (previous_centre + half >= hi - 1e-9) return std::nullopt;  // the last pass reached the end
    if (last_detected && *last_detected >= hi - 0.5) return std::nullopt;  // data to the end
    // The next-pass rule; a pass that detected nothing new still advances by a near width.
    c = last_detected ? NextPassCentre(*last_detected, top) : previous_centre + 2 * half;
    c = std::max(c, previous_centre + 0.25 * half);
  }
  c = std::min(c, hi - half);
  return AimedPass(ctx,
                   c,
                   ctx.params.stage1_standoff_mm,
                   0,
                   index % 2 == 0,
                   ctx.params.stage1_speed_mm_s,
                   ctx.params.stage1_frame_rate_hz,
                   1);
}

namespace {

int CountIn(const std::vector<int>& cells, const std::vector<char>& mask) {
  int n = 0;
  for (int k : cells) n += mask[k];
  return n;
}

// (Callers check the count first: CheckAdaptiveSize, CheckSupplementarySize, CheckStage2Size.)
std::vector<double> Leans(const AdaptiveParams& p) {
  std::vector<double> out{0};
  for (double t = p.tilt_step_deg; t <= p.max_tilt_deg + 1e-9; t += p.tilt_step_deg) {
    out.push_back(t);
    out.push_back(-t);
  }
  return out;
}

// The laser plane is normal to the pass direction (tilts are about it), so the cells a pass
// measures at along-coordinate s are those its frame at s measures: a pass cut to a stretch
// measures exactly its cells there. Stage 2 charges a pass only the stretch where it adds cells,
// so a short pass over a strip left between others is not charged the region's length.

// The world axis a pass runs along.
int AlongOf(const robot::PassSpec& p) {
  return std::abs(p.b.x() - p.a.x()) >= std::abs(p.b.y() - p.a.y()) ? 0 : 1;
}

// How long pass `p` takes: a rest-to-rest trapezoid over its length.
double PassDuration(const robot::PassSpec& p, const robot::MotionLimits& limits) {
  return robot::Trapezoid{(p.b - p.a).norm(), p.speed_mm_s, limits.acceleration_mm_s2}.Duration();
}

// `p` cut to the cell centres [lo, hi] along its axis, with two cells to spare, inside the region.
robot::PassSpec CutPass(const PlanningContext& ctx,
                        const robot::PassSpec& p,
                        double lo,
                        double hi) {
  const int ax = AlongOf(p);
  const double margin = 2 * ctx.grid.MinCell();
  lo = std::max(ctx.scan.region_min[ax], lo - margin);
  hi = std::min(ctx.scan.region_max[ax], hi + margin);
  robot::PassSpec t = p;
  const bool up = p.b[ax] >= p.a[ax];
  t.a[ax] = up ? lo : hi;
  t.b[ax] = up ? hi : lo;
  return t;
}

// The cells of `full` (the prediction of the uncut pass) that `cut` still measures: those whose
// centres lie at least half a cell inside its ends.
Prediction CutPrediction(const PlanningContext& ctx,
                         const robot::PassSpec& cut,
                         const Prediction& full) {
  const int ax = AlongOf(cut);
  const double lo = std::min(cut.a[ax], cut.b[ax]) + 0.5 * ctx.grid.cell[ax] - 1e-9;
  const double hi = std::max(cut.a[ax], cut.b[ax]) - 0.5 * ctx.grid.cell[ax] + 1e-9;
  Prediction out = full;
  out.cells.clear();
  for (int k : full.cells) {
    const double c = ctx.grid.Centre(k)[ax];
    if (c >= lo && c <= hi) out.cells.push_back(k);
  }
  return out;
}

}  // namespace

std::vector<Prediction> PredictAll(const RayCaster& model,
                                   const PlanningContext& ctx,
                                   const std::vector<robot::PassSpec>& passes) {
  std::vector<Prediction> out(passes.size());
  const unsigned n = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < n; ++t)
    threads.emplace_back([&, t] {
      for (size_t i = t; i < passes.size(); i += n)
        out[i] = PredictPass(model, ctx, passes[i]);  // rays chosen per grid
    });
  for (auto& t : threads) t.join();
  return out;
}

std::vector<char> HoleMask(const PlanningContext& ctx, const Hole& hole, const Grid& hole_grid) {
  std::vector<char> in_hole(hole_grid.Size(), 0), mask(ctx.grid.Size(), 0);
  for (int k : hole.cells) in_hole[k] = 1;
  for (int k = 0; k < ctx.grid.Size(); ++k) {
    const Vector2d c = ctx.grid.Centre(k);
    const int h = hole_grid.IndexOf(c.x(), c.y());
    mask[k] = h >= 0 && in_hole[h];
  }
  return mask;
}

std::optional<robot::PassSpec> SupplementaryPass(const RayCaster& model,
                                                 const PlanningContext& ctx,
                                                 const Hole& hole,
                                                 const Grid& hole_grid,
                                                 int stage) {
  CheckSupplementarySize(ctx);
  const std::vector<char> mask = HoleMask(ctx, hole, hole_grid);
  std::vector<robot::PassSpec> cands;
  for (int along : CandidateAxes(ctx)) {
    const PlanningContext c = WithPassAxis(ctx, along);
    const int across = 1 - along;
    const double centre = 0.5 * (hole.min[across] + hole.max[across]);
    for (int k = -3; k <= 3; ++k)
      for (double lean : Leans(ctx.params)) {
        const bool coarse = stage == 1;
        robot::PassSpec p =
            AimedPass(c,
                      centre + k * ctx.params.offset_step_mm,
                      coarse ? ctx.params.stage1_standoff_mm : ctx.scan.standoff_mm,
                      lean,
                      true,
                      coarse ? ctx.params.stage1_speed_mm_s : ctx.params.stage2_speed_mm_s,
                      coarse ? ctx.params.stage1_frame_rate_hz : ctx.params.stage2_frame_rate_hz,
                      stage);
        // Only over the hole's length (and a little more), not the whole region.
        const double margin = 2 * ctx.grid.cell.maxCoeff() + 5;
        p.a[along] = std::max(ctx.scan.region_min[along], hole.min[along] - margin);
        p.b[along] = std::min(ctx.scan.region_max[along], hole.max[along] + margin);
        if (p.b[along] - p.a[along] < 1) p.b[along] = p.a[along] + 1;
        cands.push_back(p);
      }
  }
  const auto pred = PredictAll(model, ctx, cands);
  int best = -1, best_n = 0;
  for (size_t i = 0; i < cands.size(); ++i) {
    if (stage != 1) FitPassWindow(ctx, pred[i], &cands[i]);  // its own window, rate and speed
    const int n = CountIn(pred[i].cells, mask);
    if (n > best_n) {
      best_n = n;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return std::nullopt;
  return cands[best];
}

std::vector<robot::PassSpec> SupplementaryPasses(
    const RayCaster& model,
    const PlanningContext& ctx,
    const std::vector<Hole>& holes,
    const Grid& hole_grid,
    const std::function<std::string(const robot::PassSpec&)>& accept,
    int stage) {
  // A group: holes served by one pass, with what each hole's own pass measured in it.
  struct Group {
    robot::PassSpec pass;
    std::vector<size_t> holes;
  };
  std::vector<Group> groups;
  std::vector<std::vector<char>> masks;
  std::vector<int> own;  // cells of hole h its own pass measures
  for (size_t h = 0; h < holes.size(); ++h) {
    masks.push_back(HoleMask(ctx, holes[h], hole_grid));
    own.push_back(0);
    auto p = SupplementaryPass(model, ctx, holes[h], hole_grid, stage);
    if (!p || (accept && !accept(*p).empty())) continue;
    own[h] = CountIn(PredictPass(model, ctx, *p).cells, masks[h]);
    if (own[h] > 0) groups.push_back({*p, {h}});
  }
  const robot::MotionLimits limits = robot::LimitsOf(ctx.scan, std::nullopt);
  auto duration = [&](const robot::PassSpec& p) { return PassDuration(p, limits); };
  const double margin = 2 * ctx.grid.cell.maxCoeff() + 5;
  // Merge the pair of groups whose one lengthened pass saves the most time, while one does: the
  // merges are tried in order of saving, and only those are predicted and vetted.
  for (;;) {
    struct Merge {
      double saving;
      size_t i, j;
      robot::PassSpec pass;  // group i's pass over both groups' stretches along its axis
    };
    std::vector<Merge> merges;
    for (size_t i = 0; i < groups.size(); ++i)
      for (size_t j = 0; j < groups.size(); ++j) {
        if (i == j) continue;
        const int ax = AlongOf(groups[i].pass);
        double lo = std::min(groups[i].pass.a[ax], groups[i].pass.b[ax]);
        double hi = std::max(groups[i].pass.a[ax], groups[i].pass.b[ax]);
        for (size_t h : groups[j].holes) {
          lo = std::min(lo, holes[h].min[ax] - margin);
          hi = std::max(hi, holes[h].max[ax] + margin);
        }
        lo = std::max(lo, ctx.scan.region_min[ax]);
        hi = std::min(hi, ctx.scan.region_max[ax]);
        robot::PassSpec p = groups[i].pass;
        const bool up = p.b[ax] >= p.a[ax];
        p.a[ax] = up ? lo : hi;
        p.b[ax] = up ? hi : lo;
        // Against the two passes and the least transit between them.
        const RigidTransform ei = robot::PassPose(groups[i].pass, true);
        const RigidTransform sj = robot::PassPose(groups[j].pass, false);
        const RigidTransform ej = robot::PassPose(groups[j].pass, true);
        const RigidTransform si = robot::PassPose(groups[i].pass, false);
        const double apart = duration(groups[i].pass) + duration(groups[j].pass) +
                             std::min(robot::TransitDuration(ei, sj, limits),
                                      robot::TransitDuration(ej, si, limits));
        const double saving = apart - duration(p);
        if (saving > 1e-3) merges.push_back({saving, i, j, p});
      }
    std::stable_sort(merges.begin(), merges.end(), [](const Merge& x, const Merge& y) {
      return x.saving > y.saving;
    });
    const Merge* done = nullptr;
    for (const Merge& m : merges) {
      const Prediction pr = PredictPass(model, ctx, m.pass);
      bool serves = true;
      for (const auto* g : {&groups[m.i], &groups[m.j]})
        for (size_t h : g->holes) serves = serves && CountIn(pr.cells, masks[h]) >= 0.9 * own[h];
      if (serves && (!accept || accept(m.pass).empty())) {
        done = &m;
        break;
      }
    }
    if (!done) break;
    Group g{done->pass, groups[done->i].holes};
    g.holes.insert(g.holes.end(), groups[done->j].holes.begin(), groups[done->j].holes.end());
    groups[done->i] = g;
    groups.erase(groups.begin() + static_cast<long>(done->j));
  }
  std::vector<robot::PassSpec> out;
  for (const auto& g : groups) out.push_back(g.pass);
  return out;
}

namespace {

using Accept = std::function<std::string(const robot::PassSpec&)>;

// The candidates' cells as bit sets over the grid, with the pre-covered cells, for counting what
// small sets of candidates cover.
class CellBits {
 public:
  // `cells[i]`: candidate i's cells; `pre`: the grid's pre-covered cells (1).
  CellBits(int grid_size,
           const std::vector<char>& pre,
           const std::vector<const std::vector<int>*>& cells);
  // The cells `set` and the pre-covered cells cover together; or, if that bound is below `need`,
  // the pre-covered cells plus what each candidate adds to them (still below `need`).
  int Count(std::initializer_list<size_t> set, double need) const;
  // Whether candidate i or the pre-covered cells hold cell k.
  bool In(size_t i, int k) const { return (bits_[i][k / 64] | pre_bits_[k / 64]) >> (k % 64) & 1; }

 private:
  size_t words_;
  std::vector<std::vector<uint64_t>> bits_;
  std::vector<uint64_t> pre_bits_;
  int pre_count_{0};
  std::vector<int> adds_;  // candidate i's cells not pre-covered
};

// The ends of each candidate either way, for the least transit through small sets of them.
class SmallTours {
 public:
  SmallTours(const std::vector<robot::PassSpec>& passes,
             bool turn_round,
             const robot::MotionLimits& limits,
             const std::optional<RigidTransform>& start);
  // The least transit time from the start through the passes `set` (up to three): every order,
  // each pass either way.
  double Transit(const std::vector<size_t>& set) const;

 private:
  robot::MotionLimits limits_;
  std::vector<std::array<RigidTransform, 2>> head_, tail_;
  std::vector<std::array<double, 2>> lead_;
};

// Stage 2's set cover over the candidates and what each is predicted to measure, starting from
// the cells `pre` marks as covered already (none if empty). CoverFrom runs its steps in turn: a
// greedy cover, a reverse delete, an exhaustive search of small covers, and the chosen passes cut
// to what each adds. Cut passes join the candidates as the search goes.
class CoverSearch {
 public:
  CoverSearch(const PlanningContext& ctx,
              const Stage2Candidates& cands,
              const std::vector<char>& pre,
              const Accept& accept,
              const std::optional<RigidTransform>& start,
              CoverPlan* plan)
      : ctx_(ctx),
        base_(cands),
        pre_(pre.empty() ? std::vector<char>(ctx.grid.Size(), 0) : pre),
        accept_(accept),
        start_(start),
        plan_(*plan),
        limits_(robot::LimitsOf(ctx.scan, std::nullopt)),
        dead_(cands.passes.size(), 0),
        refused_(cands.passes.size(), 0) {
    POVSCAN_THROW_UNLESS(static_cast<int>(pre_.size()) == ctx.grid.Size(),
                         "stage 2",
                         "pre-covered cells: ",
                         pre_.size(),
                         " for a grid of ",
                         ctx.grid.Size());
    std::vector<char> coverable = pre_;
    for (const auto& p : base_.predictions)
      for (int k : p.cells) coverable[k] = 1;
    plan_.candidates = static_cast<int>(base_.passes.size());
    plan_.target_cells = ctx_.grid.Size();
    plan_.coverable_cells = 0;
    for (char c : coverable) plan_.coverable_cells += c;
    plan_.covered_cells = 0;
    for (char c : pre_) plan_.covered_cells += c != 0;
  }

  // Takes the candidate with the most newly covered cells per second, cut to the stretch where it
  // adds them, until the target share of the coverable cells is covered.
  void Greedy();
  // Drops chosen passes, dearest first, while the rest still reach the target.
  void ReverseDelete();
  // Every single pass, pair and (among the 150 largest candidates) triple, and every whole pass
  // paired with another cut to what it adds, that covers as many cells as the chosen ones in
  // less time (the passes and the transits of their best order from the start).
  void Exhaustive();
  // Cuts each chosen pass in turn to the stretch where it adds cells to the others (the others
  // as already cut): together they still measure every cell the whole ones did.
  void CutToWhatEachAdds();
  // The chosen passes in their least-transit order, and their time, into the plan.
  void Finish() { std::tie(plan_.passes, plan_.predicted_time_s) = Fly(chosen_, accept_); }

 private:
  // The cheapest set found so far by one attempt of Exhaustive: whole candidates `set`, or
  // candidate `whole` and `cut`, candidate `from` cut to what it adds.
  struct Found {
    double time;
    std::vector<size_t> set;
    std::optional<robot::PassSpec> cut;
    size_t whole, from;
  };
  // Exhaustive's every single candidate, pair and (among the 150 first of `ids`) triple.
  void SmallSets(const std::vector<size_t>& ids,
                 const CellBits& bits,
                 const SmallTours& tours,
                 double need,
                 Found* f) const;
  // Exhaustive's every whole candidate with another cut to the stretch where it adds cells.
  void WholeAndCut(const std::vector<size_t>& ids,
                   const CellBits& bits,
                   const std::vector<std::vector<int>>& along_cells,
                   double need,
                   Found* f) const;
  // The first n candidates' cells, each in order along its pass.
  std::vector<std::vector<int>> AlongCells(size_t n) const;

  // Candidate i: one of the base's, or a cut pass added since.
  size_t Size() const { return base_.passes.size() + cut_passes_.size(); }
  const robot::PassSpec& Cand(size_t i) const {
    const size_t n = base_.passes.size();
    return i < n ? base_.passes[i] : cut_passes_[i - n];
  }
  const Prediction& Pred(size_t i) const {
    const size_t n = base_.predictions.size();
    return i < n ? base_.predictions[i] : cut_preds_[i - n];
  }
  double Duration(const robot::PassSpec& p) const { return PassDuration(p, limits_); }
  // The greedy's cost of a pass: its duration and a transit allowance.
  double Cost(const robot::PassSpec& p) const {
    return Duration(p) + ctx_.params.transit_overhead_s;
  }
  // Vets candidate i: false (and the refusal recorded) if `accept` refuses it.
  bool Vet(size_t i) {
    const std::string why = accept_ ? accept_(Cand(i)) : "";
    if (why.empty()) return true;
    refused_[i] = 1;
    ++plan_.rejected;
    if (plan_.rejections.size() < 10) plan_.rejections.push_back(why);
    return false;
  }
  // The passes of a set in their least-transit order (each reversal vetted with `check`) and the
  // time to fly them from the start.
  std::pair<std::vector<robot::PassSpec>, double> Fly(const std::vector<size_t>& set,
                                                      const Accept& check) const {
    std::vector<robot::PassSpec> passes;
    double t = 0;
    for (size_t i : set) {
      passes.push_back(Cand(i));
      t += Duration(Cand(i));
    }
    passes = OrderPasses(passes, limits_, ctx_.scan.turn_round, check, start_);
    return {passes, t + TransitTime(passes, limits_, start_)};
  }
  // Adds `cut`, candidate `from` cut short, as a candidate of its own (already decided on).
  size_t AddCut(const robot::PassSpec& cut, size_t from) {
    Prediction pred = CutPrediction(ctx_, cut, Pred(from));
    cut_passes_.push_back(cut);
    cut_preds_.push_back(std::move(pred));
    dead_.push_back(1);
    refused_.push_back(0);
    return Size() - 1;
  }
  // Candidate i cut to the along-axis stretch of its cells that `skip` does not hold; nullopt if
  // it has none.
  template <typename Skip>
  std::optional<robot::PassSpec> CutTo(size_t i, Skip skip) const {
    const int ax = AlongOf(Cand(i));
    double lo = 1e300, hi = -1e300;
    for (int k : Pred(i).cells)
      if (!skip(k)) {
        lo = std::min(lo, ctx_.grid.Centre(k)[ax]);
        hi = std::max(hi, ctx_.grid.Centre(k)[ax]);
      }
    if (lo > hi) return std::nullopt;
    return CutPass(ctx_, Cand(i), lo, hi);
  }
  bool Shorter(const robot::PassSpec& cut, size_t i) const {
    return (cut.b - cut.a).norm() < (Cand(i).b - Cand(i).a).norm() - 1e-6;
  }
  // Cells the chosen passes and the pre-covered cells cover together.
  int CoveredBy(const std::vector<size_t>& set) const {
    std::vector<char> cov = pre_;
    int n = 0;
    for (char c : cov) n += c != 0;
    for (size_t i : set)
      for (int k : Pred(i).cells) {
        n += !cov[k];
        cov[k] = 1;
      }
    return n;
  }

  const PlanningContext& ctx_;
  const Stage2Candidates& base_;             // the predicted candidates, then...
  std::vector<robot::PassSpec> cut_passes_;  // ...the cut passes added as the search goes
  std::vector<Prediction> cut_preds_;
  const std::vector<char> pre_;  // covered before the search (1), or not (0)
  const Accept& accept_;
  const std::optional<RigidTransform>& start_;
  CoverPlan& plan_;
  const robot::MotionLimits limits_;
  std::vector<char> dead_, refused_;
  std::vector<size_t> chosen_;
};

void CoverSearch::Greedy() {
  std::vector<char> covered = pre_;
  while (plan_.covered_cells < ctx_.params.target_fraction * plan_.coverable_cells) {
    int best = -1;
    double best_score = 0;
    robot::PassSpec best_spec;
    for (size_t i = 0; i < Size(); ++i) {
      if (dead_[i]) continue;
      int gain = 0;
      for (int k : Pred(i).cells) gain += !covered[k];
      if (gain == 0) continue;
      const robot::PassSpec t = *CutTo(i, [&](int k) { return covered[k] != 0; });
      const double score = gain / Cost(t);
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(i);
        best_spec = t;
      }
    }
    if (best < 0) break;
    dead_[best] = 1;
    if (Shorter(best_spec, best)) best = static_cast<int>(AddCut(best_spec, best));
    if (!Vet(best)) continue;
    chosen_.push_back(best);
    for (int k : Pred(best).cells) {
      plan_.covered_cells += !covered[k];
      covered[k] = 1;
    }
  }
}

void CoverSearch::ReverseDelete() {
  std::vector<size_t> order(chosen_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return Cost(Cand(chosen_[x])) > Cost(Cand(chosen_[y]));
  });
  std::vector<char> dropped(chosen_.size(), 0);
  for (size_t o : order) {
    std::vector<int> count(pre_.begin(), pre_.end());
    for (size_t i = 0; i < chosen_.size(); ++i)
      if (!dropped[i] && i != o)
        for (int k : Pred(chosen_[i]).cells) ++count[k];
    int covered_without = 0;
    for (int k = 0; k < ctx_.grid.Size(); ++k) covered_without += count[k] > 0;
    if (covered_without >= ctx_.params.target_fraction * plan_.coverable_cells) {
      dropped[o] = 1;
      plan_.covered_cells = covered_without;
      ++plan_.pruned;
    }
  }
  std::vector<size_t> kept;
  for (size_t i = 0; i < chosen_.size(); ++i)
    if (!dropped[i]) kept.push_back(chosen_[i]);
  chosen_.swap(kept);
}

CellBits::CellBits(int grid_size,
                   const std::vector<char>& pre,
                   const std::vector<const std::vector<int>*>& cells)
    : words_((grid_size + 63) / 64),
      bits_(cells.size(), std::vector<uint64_t>(words_, 0)),
      pre_bits_(words_, 0),
      adds_(cells.size(), 0) {
  for (int k = 0; k < grid_size; ++k)
    if (pre[k]) {
      pre_bits_[k / 64] |= uint64_t{1} << (k % 64);
      ++pre_count_;
    }
  for (size_t i = 0; i < cells.size(); ++i)
    for (int k : *cells[i]) {
      bits_[i][k / 64] |= uint64_t{1} << (k % 64);
      adds_[i] += !pre[k];
    }
}

// The bits set in the union of `pre` and the `n` rows, over `words` words. Cloned for the
// popcnt instruction where the CPU has it: x86-64's baseline has none, and without it the count
// is a library call, a tenth of the cover search's time. The count is the same either way.
#if defined(__x86_64__) && defined(__GNUC__)
__attribute__((target_clones("popcnt", "default")))
#endif
int UnionCount(const uint64_t* pre, const uint64_t* const* rows, size_t n, size_t words) {
  int count = 0;
  for (size_t w = 0; w < words; ++w) {
    uint64_t u = pre[w];
    for (size_t r = 0; r < n; ++r) u |= rows[r][w];
    count += __builtin_popcountll(u);
  }
  return count;
}

int CellBits::Count(std::initializer_list<size_t> set, double need) const {
  constexpr size_t kMaxSet = 8;
  POVSCAN_THROW_UNLESS(
      set.size() <= kMaxSet, "cover search", "a set of ", set.size(), " passes: at most ", kMaxSet);
  int bound = pre_count_;
  for (size_t i : set) bound += adds_[i];
  if (bound < need) return bound;
  std::array<const uint64_t*, kMaxSet> rows{};
  size_t n = 0;
  for (size_t i : set) rows[n++] = bits_[i].data();
  return UnionCount(pre_bits_.data(), rows.data(), n, words_);
}

SmallTours::SmallTours(const std::vector<robot::PassSpec>& passes,
                       bool turn_round,
                       const robot::MotionLimits& limits,
                       const std::optional<RigidTransform>& start)
    : limits_(limits), head_(passes.size()), tail_(passes.size()), lead_(passes.size()) {
  for (size_t i = 0; i < passes.size(); ++i)
    for (int o = 0; o < 2; ++o) {
      const robot::PassSpec p = o ? robot::Reversed(passes[i], turn_round) : passes[i];
      head_[i][o] = robot::PassPose(p, false);
      tail_[i][o] = robot::PassPose(p, true);
      lead_[i][o] = start ? robot::TransitDuration(*start, head_[i][o], limits_) : 0;
    }
}

double SmallTours::Transit(const std::vector<size_t>& set) const {
  std::vector<size_t> perm = set;
  std::sort(perm.begin(), perm.end());
  double best = 1e300;
  const int n = static_cast<int>(perm.size());
  do {
    for (int dirs = 0; dirs < (1 << n); ++dirs) {
      double t = lead_[perm[0]][dirs & 1];
      for (int k = 1; k < n; ++k)
        t += robot::TransitDuration(
            tail_[perm[k - 1]][dirs >> (k - 1) & 1], head_[perm[k]][dirs >> k & 1], limits_);
      best = std::min(best, t);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

std::vector<std::vector<int>> CoverSearch::AlongCells(size_t n) const {
  std::vector<std::vector<int>> out(n);
  for (size_t i = 0; i < n; ++i) {
    const int ax = AlongOf(Cand(i));
    out[i] = Pred(i).cells;
    std::stable_sort(out[i].begin(), out[i].end(), [&](int x, int y) {
      return ctx_.grid.Centre(x)[ax] < ctx_.grid.Centre(y)[ax];
    });
  }
  return out;
}

void CoverSearch::SmallSets(const std::vector<size_t>& ids,
                            const CellBits& bits,
                            const SmallTours& tours,
                            double need,
                            Found* f) const {
  // The pass durations bound the time from below; the tour is costed only when they and the
  // cells allow.
  auto consider = [&](std::initializer_list<size_t> set, double lower) {
    if (lower >= f->time || bits.Count(set, need) < need) return;
    double t = tours.Transit(set);
    for (size_t i : set) t += Duration(Cand(i));
    if (t < f->time) *f = {t, set, std::nullopt, 0, 0};
  };
  for (size_t a = 0; a < ids.size(); ++a) {
    const double ca = Duration(Cand(ids[a]));
    consider({ids[a]}, ca);
    for (size_t b = a + 1; b < ids.size(); ++b) {
      const double cb = ca + Duration(Cand(ids[b]));
      consider({ids[a], ids[b]}, cb);
      if (chosen_.size() < 3 || a >= 150 || b >= 150) continue;
      for (size_t c = b + 1; c < std::min<size_t>(ids.size(), 150); ++c)
        consider({ids[a], ids[b], ids[c]}, cb + Duration(Cand(ids[c])));
    }
  }
}

void CoverSearch::WholeAndCut(const std::vector<size_t>& ids,
                              const CellBits& bits,
                              const std::vector<std::vector<int>>& along_cells,
                              double need,
                              Found* f) const {
  for (size_t a : ids) {
    const double ca = Duration(Cand(a));
    if (ca >= f->time) continue;
    for (size_t b : ids) {
      if (b == a || bits.Count({a, b}, need) < need) continue;
      const auto& cells = along_cells[b];
      size_t lo = 0, hi = cells.size();
      while (lo < hi && bits.In(a, cells[lo])) ++lo;
      while (hi > lo && bits.In(a, cells[hi - 1])) --hi;
      if (lo == hi) continue;  // b adds nothing: a alone was considered
      const int ax = AlongOf(Cand(b));
      const robot::PassSpec cut = CutPass(
          ctx_, Cand(b), ctx_.grid.Centre(cells[lo])[ax], ctx_.grid.Centre(cells[hi - 1])[ax]);
      if (ca + Duration(cut) >= f->time) continue;
      const auto order =
          OrderPasses({Cand(a), cut}, limits_, ctx_.scan.turn_round, nullptr, start_);
      const double t = ca + Duration(cut) + TransitTime(order, limits_, start_);
      if (t < f->time) *f = {t, {}, cut, a, b};
    }
  }
}

void CoverSearch::Exhaustive() {
  if (chosen_.size() < 2) return;
  const size_t nc = Size();
  std::vector<robot::PassSpec> passes;
  std::vector<const std::vector<int>*> cells;
  for (size_t i = 0; i < nc; ++i) {
    passes.push_back(Cand(i));
    cells.push_back(&Pred(i).cells);
  }
  const SmallTours tours(passes, ctx_.scan.turn_round, limits_, start_);
  const CellBits bits(ctx_.grid.Size(), pre_, cells);
  const std::vector<std::vector<int>> along_cells = AlongCells(nc);
  // As much as the greedy cover reaches (not merely the target): cheaper, not worse.
  const double need = plan_.covered_cells;
  double best_cost = Fly(chosen_, nullptr).second;
  for (int attempt = 0; attempt < 5; ++attempt) {
    std::vector<size_t> ids;
    for (size_t i = 0; i < nc; ++i)
      if (!refused_[i] && !Pred(i).cells.empty()) ids.push_back(i);
    std::sort(ids.begin(), ids.end(), [&](size_t x, size_t y) {
      return Pred(x).cells.size() > Pred(y).cells.size();
    });
    Found f{best_cost, {}, std::nullopt, 0, 0};
    SmallSets(ids, bits, tours, need, &f);
    WholeAndCut(ids, bits, along_cells, need, &f);
    if (f.cut) f.set = {f.whole, AddCut(*f.cut, f.from)};
    if (f.set.empty()) return;
    bool ok = true;
    for (size_t i : f.set)
      if (std::find(chosen_.begin(), chosen_.end(), i) == chosen_.end()) ok = Vet(i) && ok;
    if (!ok) {
      if (f.cut) refused_[f.from] = 1;  // not found again in the next attempt
      continue;
    }
    plan_.improved_from = static_cast<int>(chosen_.size());
    chosen_ = f.set;
    best_cost = f.time;
    plan_.covered_cells = CoveredBy(chosen_);
    return;
  }
}

void CoverSearch::CutToWhatEachAdds() {
  for (size_t x = 0; x < chosen_.size(); ++x) {
    std::vector<char> others = pre_;
    for (size_t y = 0; y < chosen_.size(); ++y)
      if (y != x)
        for (int k : Pred(chosen_[y]).cells) others[k] = 1;
    const size_t i = chosen_[x];
    const auto cut = CutTo(i, [&](int k) { return others[k] != 0; });
    if (!cut || !Shorter(*cut, i)) continue;
    const size_t j = AddCut(*cut, i);
    if (Vet(j)) chosen_[x] = j;
  }
}

}  // namespace

Stage2Candidates PredictStage2Candidates(const RayCaster& model, const PlanningContext& ctx) {
  CheckStage2Size(ctx);
  Stage2Candidates out;
  std::vector<robot::PassSpec>& cands = out.passes;
  for (int along : CandidateAxes(ctx)) {
    const PlanningContext c = WithPassAxis(ctx, along);
    const int across = 1 - along;
    const double lo = ctx.scan.region_min[across], hi = ctx.scan.region_max[across];
    // As many offsets as CheckStage2Size counted, also where lo is too large for the step to
    // change it.
    const double aims = std::floor((hi - lo + 1e-9) / ctx.params.offset_step_mm) + 1;
    for (double standoff : ctx.params.standoffs)
      for (double lean : Leans(ctx.params))
        for (double aim = lo, i = 0; aim <= hi + 1e-9 && i <= aims;
             aim += ctx.params.offset_step_mm, ++i)
          cands.push_back(AimedPass(c,
                                    aim,
                                    standoff,
                                    lean,
                                    true,
                                    ctx.params.stage2_speed_mm_s,
                                    ctx.params.stage2_frame_rate_hz,
                                    2));
  }
  out.predictions = PredictAll(model, ctx, cands);
  // Each candidate at the rate and speed its own window allows, so that the cover weighs the
  // time it will really take.
  for (size_t i = 0; i < cands.size(); ++i) FitPassWindow(ctx, out.predictions[i], &cands[i]);
  return out;
}

CoverPlan CoverFrom(const PlanningContext& ctx,
                    const Stage2Candidates& cands,
                    const std::vector<char>& pre_covered,
                    const Accept& accept,
                    const std::optional<RigidTransform>& start) {
  CoverPlan plan;
  CoverSearch search(ctx, cands, pre_covered, accept, start, &plan);
  search.Greedy();
  search.ReverseDelete();
  search.Exhaustive();
  search.CutToWhatEachAdds();
  search.Finish();
  return plan;
}

CoverPlan PlanStage2(const RayCaster& model,
                     const PlanningContext& ctx,
                     const Accept& accept,
                     const std::optional<RigidTransform>& start) {
  return CoverFrom(ctx, PredictStage2Candidates(model, ctx), {}, accept, start);
}

double PassesTime(const std::vector<robot::PassSpec>& passes,
                  const robot::MotionLimits& limits,
                  const std::optional<RigidTransform>& start) {
  double t = TransitTime(passes, limits, start);
  for (const auto& p : passes) t += PassDuration(p, limits);
  return t;
}

double TransitTime(const std::vector<robot::PassSpec>& passes,
                   const robot::MotionLimits& limits,
                   const std::optional<RigidTransform>& start) {
  double t = 0;
  for (size_t i = 0; i < passes.size(); ++i) {
    const RigidTransform to = robot::PassPose(passes[i], false);
    if (i > 0)
      t += robot::TransitDuration(robot::PassPose(passes[i - 1], true), to, limits);
    else if (start)
      t += robot::TransitDuration(*start, to, limits);
  }
  return t;
}

std::vector<robot::PassSpec> OrderPasses(
    const std::vector<robot::PassSpec>& passes,
    const robot::MotionLimits& limits,
    bool turn_round,
    const std::function<std::string(const robot::PassSpec&)>& accept,
    const std::optional<RigidTransform>& start) {
  const int n = static_cast<int>(passes.size());
  if (n == 0) return {};
  // Node 2i: pass i as given; node 2i+1: the same line of sight travelled the other way (the
  // probe turned round or passing backwards, as `turn_round` says), if it is accepted.
  std::vector<robot::PassSpec> node(2 * n);
  std::vector<char> usable(2 * n, 1);
  for (int i = 0; i < n; ++i) {
    node[2 * i] = passes[i];
    const robot::PassSpec r = robot::Reversed(passes[i], turn_round);
    node[2 * i + 1] = r;
    usable[2 * i + 1] = !accept || accept(r).empty();
  }
  const int m = 2 * n;
  std::vector<double> first(m, 0), link(m * m, 0);
  for (int u = 0; u < m; ++u) {
    if (start) first[u] = robot::TransitDuration(*start, robot::PassPose(node[u], false), limits);
    for (int v = 0; v < m; ++v)
      link[u * m + v] = robot::TransitDuration(
          robot::PassPose(node[u], true), robot::PassPose(node[v], false), limits);
  }
  std::vector<int> order;  // nodes
  if (n <= 12) {
    // Held-Karp: best[mask][u] = least transit time through the passes in mask, ending at u.
    const size_t full = size_t{1} << n;
    std::vector<double> best(full * m, 1e300);
    std::vector<int> from(full * m, -1);
    for (int u = 0; u < m; ++u)
      if (usable[u]) best[(size_t{1} << (u / 2)) * m + u] = first[u];
    for (size_t mask = 1; mask < full; ++mask)
      for (int u = 0; u < m; ++u) {
        const double b = best[mask * m + u];
        if (b >= 1e300) continue;
        for (int v = 0; v < m; ++v) {
          if (!usable[v] || (mask >> (v / 2) & 1)) continue;
          const size_t next = mask | size_t{1} << (v / 2);
          const double c = b + link[u * m + v];
          if (c < best[next * m + v]) {
            best[next * m + v] = c;
            from[next * m + v] = u;
          }
        }
      }
    int u = -1;
    for (int v = 0; v < m; ++v)
      if (u < 0 || best[(full - 1) * m + v] < best[(full - 1) * m + u]) u = v;
    for (size_t mask = full - 1; u >= 0;) {
      order.push_back(u);
      const int prev = from[mask * m + u];
      mask &= ~(size_t{1} << (u / 2));
      u = prev;
    }
    std::reverse(order.begin(), order.end());
  } else {
    std::vector<char> done(n, 0);
    int u = -1;
    for (int k = 0; k < n; ++k) {
      int v_best = -1;
      for (int v = 0; v < m; ++v) {
        if (!usable[v] || done[v / 2]) continue;
        const double c = u < 0 ? first[v] : link[u * m + v];
        const double cb = v_best < 0 ? 1e300 : u < 0 ? first[v_best] : link[u * m + v_best];
        if (c < cb) v_best = v;
      }
      done[v_best / 2] = 1;
      order.push_back(v_best);
      u = v_best;
    }
  }
  std::vector<robot::PassSpec> out;
  for (int u : order) out.push_back(node[u]);
  return out;
}

std::vector<SurfaceSample> PredictedSamples(const RayCaster& model,
                                            const PlanningContext& ctx,
                                            const std::vector<Prediction>& predictions,
                                            const std::vector<char>* scannable) {
  std::vector<char> covered(ctx.grid.Size(), 0);
  for (const auto& p : predictions)
    for (int k : p.cells) covered[k] = 1;
  std::vector<SurfaceSample> samples;
  for (int k = 0; k < ctx.grid.Size(); ++k) {
    const Vector2d c = ctx.grid.Centre(k);
    const auto hit = model.Cast(Vector3d(c.x(), c.y(), 1e5), Vector3d(0, 0, -1));
    if (!hit) continue;
    samples.push_back({hit->p_W, hit->n_W, !scannable || (*scannable)[k] != 0, covered[k] != 0});
  }
  return samples;
}

double PredictedCoverage(const RayCaster& model,
                         const PlanningContext& ctx,
                         const std::vector<Prediction>& predictions,
                         const std::vector<char>* scannable) {
  int n = 0, hit = 0;
  for (const auto& s : PredictedSamples(model, ctx, predictions, scannable)) {
    n += s.scannable;
    hit += s.scannable && s.covered;
  }
  return n ? static_cast<double>(hit) / n : 0;
}

std::vector<char> ScannableCells(const RayCaster& truth,
                                 const PlanningContext& ctx,
                                 const CoverageParams& coverage) {
  CoverageParams p = coverage;
  p.sample_step_mm = ctx.grid.MinCell();
  const Vector2d lo = ctx.grid.origin;
  const Vector2d hi =
      lo + Vector2d(ctx.grid.nx * ctx.grid.cell.x(), ctx.grid.ny * ctx.grid.cell.y());
  std::vector<char> mask(ctx.grid.Size(), 0);
  for (const auto& s :
       SampleScannableSurface(truth, *ctx.probe, lo, hi, ctx.scan.standoff_mm, p, ctx.scan.budget))
    if (const int k = ctx.grid.IndexOf(s.p.x(), s.p.y()); k >= 0 && s.scannable) mask[k] = 1;
  return mask;
}

}  // namespace povscan::planner
