#include "planner/adaptive_size.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "planner/plan_choice.h"
#include "robot/scan_size.h"

namespace povscan::planner {

using Eigen::Vector2d;

namespace {

// Tilts tried per pass (Leans in adaptive.cc): 0 and +-k step up to max_tilt_deg.
double LeanCount(const AdaptiveParams& p) {
  return 1 + 2 * std::floor((p.max_tilt_deg + 1e-9) / p.tilt_step_deg);
}

// Offsets stage 2 tries across `extent` (every offset_step_mm from one side to the other).
double AimCount(double extent, const AdaptiveParams& p) {
  return std::floor((extent + 1e-9) / p.offset_step_mm) + 1;
}

// Laser rays PredictPass casts for one pass of `length` (poses a cell apart, rays less than a cell
// apart at the far range).
double RaysPerPass(const PlanningContext& c, double length) {
  const FovTrapezoid& t = c.fov;
  const double cell = c.params.cell_mm;
  const double fan = std::min(
      c.probe->laser.fan_half_angle_deg * M_PI / 180,
      std::max(std::atan2(t.half_near_mm, t.near_mm), std::atan2(t.half_far_mm, t.far_mm)) + 1e-3);
  const double rays = std::max(8.0, std::ceil(2 * t.far_mm * std::tan(fan) / (0.7 * cell)));
  const double poses = std::max(1.0, std::ceil(length / cell)) + 1;
  return poses * rays;
}

// With plan_choice: cost, the passes of the rasters the choice predicts (RasterCandidate in
// planner/plan_choice.h) and their rays.
void AddRasterChoiceSize(const PlanningContext& c, AdaptiveSize* s) {
  if (c.params.plan_choice != PlanChoice::kCost || !c.probe) return;
  const Vector2d extent = c.scan.region_max - c.scan.region_min;
  for (int along : CandidateAxes(c))
    for (double overlap : kRasterOverlaps) {
      const robot::ScanParams scan = RasterCandidateScan(c, along, overlap);
      const double n = robot::PredictScanSize(scan, LineWidthAt(*c.probe, scan.standoff_mm)).passes;
      s->raster_passes += n;
      s->ray_casts += n * RaysPerPass(c, extent[along]);
    }
}

const std::vector<SizeDriver<PlanningContext>>& AdaptiveDrivers() {
  static const AdaptiveParams d;
  static const robot::ScanParams s;
  // Rates and steps first, extents last (DrivingKey takes the first reset that fits).
  static const std::vector<SizeDriver<PlanningContext>> kDrivers = {
      {"adaptive.cell_mm", [](PlanningContext* c) { c->params.cell_mm = d.cell_mm; }},
      {"adaptive.tilt_step_deg",
       [](PlanningContext* c) { c->params.tilt_step_deg = d.tilt_step_deg; }},
      {"adaptive.offset_step_mm",
       [](PlanningContext* c) { c->params.offset_step_mm = d.offset_step_mm; }},
      {"adaptive.stage1_speed",
       [](PlanningContext* c) { c->params.stage1_speed_mm_s = d.stage1_speed_mm_s; }},
      {"adaptive.stage1_frame_rate",
       [](PlanningContext* c) { c->params.stage1_frame_rate_hz = d.stage1_frame_rate_hz; }},
      {"adaptive.stage2_speed",
       [](PlanningContext* c) { c->params.stage2_speed_mm_s = s.speed_mm_s; }},
      {"adaptive.stage2_frame_rate",
       [](PlanningContext* c) { c->params.stage2_frame_rate_hz = s.frame_rate_hz; }},
      {"scan.acceleration",
       [](PlanningContext* c) { c->scan.acceleration_mm_s2 = s.acceleration_mm_s2; }},
      {"adaptive.max_tilt_deg",
       [](PlanningContext* c) { c->params.max_tilt_deg = d.max_tilt_deg; }},
      {"adaptive.standoffs",
       [](PlanningContext* c) { c->params.standoffs = {c->scan.standoff_mm}; }},
      {"scan.region",
       [](PlanningContext* c) {
         c->scan.region_min = s.region_min;
         c->scan.region_max = s.region_max;
       }},
  };
  return kDrivers;
}

// One predicted size to check: its kind, and whether it grows with the region (the key named
// when no reset of a key shrinks it).
struct SizeCheck {
  WorkKind kind;
  double AdaptiveSize::*member;
  bool regional{true};
};

void CheckSizes(const PlanningContext& ctx, const std::vector<SizeCheck>& sizes) {
  const AdaptiveSize size = PredictAdaptiveSize(ctx);
  for (const SizeCheck& check : sizes) {
    const auto member = check.member;
    if (WithinLimit(ctx.scan.budget.limits, check.kind, size.*member)) continue;
    std::string key = DrivingKey(
        ctx,
        AdaptiveDrivers(),
        [&](const PlanningContext& c) { return PredictAdaptiveSize(c).*member; },
        ctx.scan.budget.limits.Of(check.kind),
        check.regional ? "scan.region" : "");
    // Stage 2 flies at the scan's speed and frame rate unless `adaptive:` sets its own.
    const auto& src = ctx.scan.budget.sources;
    if (key == "adaptive.stage2_speed" && !src.Has(key)) key = "scan.speed";
    if (key == "adaptive.stage2_frame_rate" && !src.Has(key)) key = "scan.frame_rate";
    CheckWork(ctx.scan.budget, check.kind, size.*member, key);
  }
}

struct PassesInputs {
  std::vector<robot::PassSpec> passes;
  robot::MotionLimits limits;
  std::optional<robot::RotaryTable> table;
};

}  // namespace

double GridCells(const Vector2d& lo, const Vector2d& hi, const Vector2d& cell) {
  const double nx = std::max(1.0, std::ceil((hi.x() - lo.x()) / cell.x() - 1e-9));
  const double ny = std::max(1.0, std::ceil((hi.y() - lo.y()) / cell.y() - 1e-9));
  return nx * ny;
}

void CheckGridSize(const robot::ScanParams& scan, double cell_mm, const std::string& cell_key) {
  const double cells = GridCells(scan.region_min, scan.region_max, Vector2d::Constant(cell_mm));
  if (WithinLimit(scan.budget.limits, WorkKind::kGridCells, cells)) return;
  // The cell size drives it if the default cell would fit, else the region.
  const double default_cells =
      GridCells(scan.region_min, scan.region_max, Vector2d::Constant(AdaptiveParams{}.cell_mm));
  const bool cell_drives = cell_mm < AdaptiveParams{}.cell_mm &&
                           WithinLimit(scan.budget.limits, WorkKind::kGridCells, default_cells);
  CheckWork(scan.budget, WorkKind::kGridCells, cells, cell_drives ? cell_key : "scan.region");
}

AdaptiveSize PredictAdaptiveSize(const PlanningContext& c) {
  AdaptiveSize s;
  const AdaptiveParams& p = c.params;
  const Vector2d extent = c.scan.region_max - c.scan.region_min;
  s.grid_cells = GridCells(c.scan.region_min, c.scan.region_max, Vector2d::Constant(p.cell_mm));
  // Stage 1: along its axis, cells at least the distance between its profiles.
  const int s1_along = Stage1Axis(c), s1_across = 1 - s1_along;
  Vector2d s1_cell = Vector2d::Constant(p.cell_mm);
  s1_cell[s1_along] =
      std::max(p.cell_mm, std::ceil(p.stage1_speed_mm_s / p.stage1_frame_rate_hz) + 1);
  s.stage1_grid_cells = GridCells(c.scan.region_min, c.scan.region_max, s1_cell);
  const double half = c.fov.CutAbove(p.stage1_standoff_mm).half_near_mm;
  s.stage1_passes = std::ceil(extent[s1_across] / (0.25 * half)) + 1;
  const double s1_pass_s =
      robot::Trapezoid{extent[s1_along], p.stage1_speed_mm_s, c.scan.acceleration_mm_s2}.Duration();
  s.stage1_frames = s.stage1_passes * (std::floor(s1_pass_s * p.stage1_frame_rate_hz) + 1);
  s.ray_casts = s.stage1_passes * RaysPerPass(c, extent[s1_along]);
  // A stage-2 pass is cut to the cells it adds, with two cells to spare at each end.
  // With `pass_timing: window` a pass flies at its window's rate, at least the full sensor's, at
  // most the planned spacing apart (planner/pass_window.h): fewest frames at that rate.
  double s2_rate = p.stage2_frame_rate_hz, s2_speed = p.stage2_speed_mm_s;
  if (p.pass_timing == PassTiming::kWindow && c.probe && !c.probe->cameras.empty()) {
    int rows = 0;
    for (const auto& cam : c.probe->cameras) rows = std::max(rows, cam.height);
    s2_rate = c.probe->timing.MaxFrameRate(rows);
    s2_speed = p.stage2_speed_mm_s / p.stage2_frame_rate_hz * s2_rate;
  }
  const double s2_pass_s =
      robot::Trapezoid{4 * p.cell_mm, s2_speed, c.scan.acceleration_mm_s2}.Duration();
  s.stage2_pass_frames = std::floor(s2_pass_s * s2_rate) + 1;
  // Supplementary passes (12 occlusions at most) and stage 2, along each candidate axis.
  constexpr double kHoles = 12, kOffsets = 7;
  for (int along : CandidateAxes(c)) {
    const double supp = kHoles * kOffsets * LeanCount(p);
    const double cands =
        static_cast<double>(p.standoffs.size()) * LeanCount(p) * AimCount(extent[1 - along], p);
    s.supplementary_candidates += supp;
    s.stage2_candidates += cands;
    s.ray_casts += (supp + cands) * RaysPerPass(c, extent[along]);
  }
  s.cover_cells = s.stage2_candidates * s.grid_cells;
  AddRasterChoiceSize(c, &s);
  return s;
}

void CheckAdaptiveSize(const PlanningContext& ctx) {
  CheckSizes(ctx,
             {{WorkKind::kGridCells, &AdaptiveSize::grid_cells},
              {WorkKind::kGridCells, &AdaptiveSize::stage1_grid_cells},
              {WorkKind::kPasses, &AdaptiveSize::stage1_passes},
              {WorkKind::kFrames, &AdaptiveSize::stage1_frames},
              {WorkKind::kFrames, &AdaptiveSize::stage2_pass_frames, false}});
  CheckSupplementarySize(ctx);
  CheckStage2Size(ctx);
}

void CheckSupplementarySize(const PlanningContext& ctx) {
  CheckSizes(ctx, {{WorkKind::kCandidates, &AdaptiveSize::supplementary_candidates, false}});
}

void CheckStage2Size(const PlanningContext& ctx) {
  CheckSizes(ctx,
             {{WorkKind::kCandidates, &AdaptiveSize::stage2_candidates},
              {WorkKind::kPasses, &AdaptiveSize::raster_passes},
              {WorkKind::kCoverCells, &AdaptiveSize::cover_cells},
              {WorkKind::kRayCasts, &AdaptiveSize::ray_casts}});
}

void CheckPassesSize(const PlanningContext& ctx,
                     const std::vector<robot::PassSpec>& passes,
                     const std::optional<robot::RotaryTable>& table) {
  const robot::MotionLimits limits = robot::LimitsOf(ctx.scan, table);
  const robot::PlanSize size = robot::PredictPassesSize(passes, limits, table);
  const WorkBudget& budget = ctx.scan.budget;
  // Stage 2 flies at adaptive.stage2_speed and _frame_rate if the file sets them, else at the
  // scan's.
  const bool s2_speed = budget.sources.Has("adaptive.stage2_speed");
  const bool s2_rate = budget.sources.Has("adaptive.stage2_frame_rate");
  using Driver = SizeDriver<PassesInputs>;
  static const AdaptiveParams d;
  static const robot::ScanParams s;
  const std::vector<Driver> drivers = {
      {"adaptive.stage1_speed",
       [](PassesInputs* in) {
         for (auto& p : in->passes)
           if (p.stage == 1) p.speed_mm_s = d.stage1_speed_mm_s;
       }},
      {"adaptive.stage1_frame_rate",
       [](PassesInputs* in) {
         for (auto& p : in->passes)
           if (p.stage == 1) p.frame_rate_hz = d.stage1_frame_rate_hz;
       }},
      {s2_speed ? "adaptive.stage2_speed" : "scan.speed",
       [](PassesInputs* in) {
         for (auto& p : in->passes)
           if (p.stage == 2) p.speed_mm_s = s.speed_mm_s;
       }},
      {s2_rate ? "adaptive.stage2_frame_rate" : "scan.frame_rate",
       [](PassesInputs* in) {
         for (auto& p : in->passes)
           if (p.stage == 2) p.frame_rate_hz = s.frame_rate_hz;
       }},
      {"scan.acceleration",
       [](PassesInputs* in) { in->limits.acceleration_mm_s2 = s.acceleration_mm_s2; }},
      {"scan.transit_speed",
       [](PassesInputs* in) { in->limits.transit_speed_mm_s = s.speed_mm_s; }},
  };
  const PassesInputs in{passes, limits, table};
  for (auto [kind, value] : {std::pair{WorkKind::kFrames, size.frames},
                             std::pair{WorkKind::kPathSamples, size.path_samples}}) {
    if (WithinLimit(budget.limits, kind, value)) continue;
    const bool frames = kind == WorkKind::kFrames;
    const std::string key = DrivingKey(
        in,
        drivers,
        [&](const PassesInputs& x) {
          const auto z = robot::PredictPassesSize(x.passes, x.limits, x.table);
          return frames ? z.frames : z.path_samples;
        },
        budget.limits.Of(kind));
    CheckWork(budget, kind, value, key);
  }
}

}  // namespace povscan::planner
