#include "planner/plan_choice.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "planner/pass_window.h"

namespace povscan::planner {
namespace {

std::string RasterName(int along, double overlap) {
  return Str("raster_", along == 1 ? "y" : "x", "_o", static_cast<int>(std::round(overlap * 100)));
}

int Count(const std::vector<char>& mask) {
  return static_cast<int>(std::count_if(mask.begin(), mask.end(), [](char c) { return c != 0; }));
}

void Mark(const Prediction& p, std::vector<char>* mask) {
  for (int k : p.cells) (*mask)[k] = 1;
}

robot::MotionLimits Limits(const PlanningContext& ctx) {
  return robot::LimitsOf(ctx.scan, std::nullopt);
}

// A candidate flying `passes` and covering `covered` cells: in its least-transit order from
// `start` (reversals not yet vetted) and timed as the set cover times its passes.
PlanCandidate Unvetted(const std::string& name,
                       const std::vector<robot::PassSpec>& passes,
                       int covered,
                       int raster_passes,
                       const PlanningContext& ctx,
                       const std::optional<RigidTransform>& start) {
  PlanCandidate c;
  c.name = name;
  c.raster_passes = raster_passes;
  c.plan.passes = OrderPasses(passes, Limits(ctx), ctx.scan.turn_round, nullptr, start);
  c.plan.predicted_time_s = PassesTime(c.plan.passes, Limits(ctx), start);
  c.plan.covered_cells = covered;
  return c;
}

// Vets each pass of `c`, then orders them again with only accepted reversals and re-times them.
void Vet(PlanCandidate* c,
         const PlanningContext& ctx,
         const PassCheck& accept,
         const std::optional<RigidTransform>& start) {
  c->vetted = true;
  if (!accept) return;
  for (const auto& p : c->plan.passes)
    if (std::string why = accept(p); !why.empty()) {
      c->refused = why;
      return;
    }
  c->plan.passes = OrderPasses(c->plan.passes, Limits(ctx), ctx.scan.turn_round, accept, start);
  c->plan.predicted_time_s = PassesTime(c->plan.passes, Limits(ctx), start);
}

// The candidate to fly: of those not refused, the cheapest reaching the target; if none does, the
// one covering most cells, then the cheapest. -1 if every one is refused.
int Best(const PlanChoiceResult& r) {
  int best = -1;
  auto better = [&](size_t i) {
    if (best < 0) return true;
    const PlanCandidate &a = r.candidates[i], &b = r.candidates[best];
    if (r.Reaches(i) != r.Reaches(best)) return r.Reaches(i);
    if (!r.Reaches(i) && a.plan.covered_cells != b.plan.covered_cells)
      return a.plan.covered_cells > b.plan.covered_cells;
    return a.plan.predicted_time_s < b.plan.predicted_time_s;
  };
  for (size_t i = 0; i < r.candidates.size(); ++i)
    if (r.candidates[i].refused.empty() && better(i)) best = static_cast<int>(i);
  return best;
}

// A raster candidate with the cells it and stage 1 cover.
struct Raster {
  std::string name;
  std::vector<robot::PassSpec> passes;
  std::vector<char> cells;
};

// Every raster of CandidateAxes x kRasterOverlaps, each from the pre-covered cells.
std::vector<Raster> Rasters(const RayCaster& model,
                            const PlanningContext& ctx,
                            const std::vector<char>& pre) {
  std::vector<Raster> out;
  for (int along : CandidateAxes(ctx))
    for (double overlap : kRasterOverlaps) {
      Raster r{RasterName(along, overlap), {}, pre};
      r.passes = RasterCandidate(model, ctx, along, overlap, &r.cells);
      out.push_back(std::move(r));
    }
  return out;
}

// The raster's passes, then stage 2's cover of what they (and stage 1) leave; nullopt if the
// raster leaves nothing stage 2 would add.
std::optional<PlanCandidate> Mixture(const PlanningContext& ctx,
                                     const Stage2Candidates& cands,
                                     const Raster& r,
                                     const PassCheck& accept,
                                     const std::optional<RigidTransform>& start) {
  const CoverPlan rest = CoverFrom(ctx, cands, r.cells, accept, start);
  if (rest.passes.empty()) return std::nullopt;
  std::vector<robot::PassSpec> passes = r.passes;
  passes.insert(passes.end(), rest.passes.begin(), rest.passes.end());
  PlanCandidate m = Unvetted(r.name + "+stage2",
                             passes,
                             rest.covered_cells,
                             static_cast<int>(r.passes.size()),
                             ctx,
                             start);
  const std::vector<robot::PassSpec> ordered = std::move(m.plan.passes);
  const double time = m.plan.predicted_time_s;
  m.plan = rest;  // the cover's figures (candidates, refusals), with the whole plan's passes
  m.plan.passes = ordered;
  m.plan.predicted_time_s = time;
  return m;
}

}  // namespace

robot::ScanParams RasterCandidateScan(const PlanningContext& ctx, int along, double overlap) {
  robot::ScanParams scan = ctx.scan;
  scan.pattern = robot::ScanPattern::kRaster;
  scan.pass_direction = along == 1 ? robot::PassAxis::kY : robot::PassAxis::kX;
  scan.pass_overlap = overlap;
  scan.table_angles = {0};
  return scan;
}

std::vector<robot::PassSpec> RasterCandidate(const RayCaster& model,
                                             const PlanningContext& ctx,
                                             int along,
                                             double overlap,
                                             std::vector<char>* cells) {
  const robot::ScanParams scan = RasterCandidateScan(ctx, along, overlap);
  std::vector<robot::PassSpec> passes = robot::RasterPasses(
      scan, ctx.z_top + scan.standoff_mm, LineWidthAt(*ctx.probe, scan.standoff_mm));
  for (auto& p : passes) {
    p.stage = 2;  // its own window, rate and speed, as a stage-2 pass
    const Prediction pred = PredictPass(model, ctx, p);
    FitPassWindow(ctx, pred, &p);
    if (cells) Mark(pred, cells);
  }
  return passes;
}

std::vector<char> WellSpacedCells(const RayCaster& model,
                                  const PlanningContext& ctx,
                                  const std::vector<robot::PassSpec>& flown) {
  std::vector<char> out(ctx.grid.Size(), 0);
  for (const auto& p : flown) {
    const Prediction pred = PredictPass(model, ctx, p);
    if (pred.cells.empty()) continue;
    const double allowed =
        ToleranceSpacing(ctx.tolerance_mm, LineStepAt(*ctx.probe, pred.depth_max));
    if (p.speed_mm_s / p.frame_rate_hz <= allowed + 1e-12) Mark(pred, &out);
  }
  return out;
}

PlanChoiceResult ChoosePlan(const RayCaster& model,
                            const PlanningContext& ctx,
                            const std::vector<char>& pre_covered,
                            const PassCheck& accept,
                            const std::optional<RigidTransform>& start) {
  return ChoosePlan(model, ctx, PredictStage2Candidates(model, ctx), pre_covered, accept, start);
}

PlanChoiceResult ChoosePlan(const RayCaster& model,
                            const PlanningContext& ctx,
                            const Stage2Candidates& cands,
                            const std::vector<char>& pre_covered,
                            const PassCheck& accept,
                            const std::optional<RigidTransform>& start) {
  const std::vector<char> pre =
      pre_covered.empty() ? std::vector<char>(ctx.grid.Size(), 0) : pre_covered;
  PlanChoiceResult r;
  r.target_fraction = ctx.params.target_fraction;
  const std::vector<Raster> rasters = Rasters(model, ctx, pre);
  std::vector<char> reference = pre;
  for (const auto& p : cands.predictions) Mark(p, &reference);
  for (const Raster& ra : rasters)
    for (size_t k = 0; k < reference.size(); ++k) reference[k] |= ra.cells[k];
  r.reference_cells = Count(reference);
  r.pre_covered_cells = Count(pre);
  PlanCandidate two;
  two.name = "two_stage";
  two.plan = CoverFrom(ctx, cands, pre, accept, start);
  two.vetted = true;  // the cover vets its passes and their order
  r.candidates.push_back(std::move(two));
  for (const Raster& ra : rasters)
    r.candidates.push_back(Unvetted(
        ra.name, ra.passes, Count(ra.cells), static_cast<int>(ra.passes.size()), ctx, start));
  for (const Raster& ra : rasters)
    if (auto m = Mixture(ctx, cands, ra, accept, start)) r.candidates.push_back(std::move(*m));
  for (auto& c : r.candidates) c.plan.coverable_cells = r.reference_cells;
  // Vet the best until the best is one that has been vetted (vetting may refuse or re-time it).
  for (int b = Best(r); b >= 0; b = Best(r)) {
    if (r.candidates[b].vetted) {
      r.chosen = b;
      break;
    }
    Vet(&r.candidates[b], ctx, accept, start);
  }
  POVSCAN_THROW_UNLESS(r.chosen >= 0, "adaptive plan", "every candidate plan is refused");
  return r;
}

}  // namespace povscan::planner
