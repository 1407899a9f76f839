// The passes after stage 1 chosen by predicted cost (planner/plan_choice.h, issue #18 s.2), with
// the exact geometry as the model: the chosen candidate is the cheapest that reaches the target,
// rasters fly in their own windows, a mixture covers what its raster misses, and stage 1's cells
// count only where its profiles are close enough.

#include "planner/plan_choice.h"

#include <gmock/gmock.h>

#include "core/error.h"
#include "planner/pass_window.h"
#include "tests/test_utilities/paper_probe.h"
#include "tests/test_utilities/step_block.h"

namespace povscan::planner {
namespace {

using test::StepBlock;

Workpiece Plate() {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-80, -80, 0}, {80, 80, 10}});
  return w;
}

robot::ScanParams Scan() { return test::StepBlockScan(); }

const Probe& TheProbe() {
  static const Probe probe = test::PaperProbe();
  return probe;
}

const PlanCandidate* Find(const PlanChoiceResult& r, const std::string& name) {
  for (const auto& c : r.candidates)
    if (c.name == name) return &c;
  return nullptr;
}

// Every candidate's name, coverage and time, for failure messages.
std::string Describe(const PlanChoiceResult& r) {
  std::string out = Str("chosen ", r.Chosen().name, ";");
  for (size_t i = 0; i < r.candidates.size(); ++i)
    out += Str(" ",
               r.candidates[i].name,
               " ",
               r.Fraction(i),
               " ",
               r.candidates[i].plan.predicted_time_s,
               " s",
               r.candidates[i].refused.empty() ? "" : " refused",
               ";");
  return out;
}

// The choice's own rule, checked against every candidate: none that reaches the target and is
// not refused is cheaper than the chosen one, and the chosen one reaches it if any does.
void ExpectCheapestReaching(const PlanChoiceResult& r) {
  ASSERT_GE(r.chosen, 0);
  SCOPED_TRACE(Describe(r));
  if (getenv("DESCRIBE")) std::cerr << Describe(r) << "\n";
  bool any = false;
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    if (!r.candidates[i].refused.empty() || !r.Reaches(i)) continue;
    any = true;
    EXPECT_LE(r.Chosen().plan.predicted_time_s, r.candidates[i].plan.predicted_time_s + 1e-9)
        << r.candidates[i].name << " is cheaper than the chosen " << r.Chosen().name;
  }
  EXPECT_EQ(r.Reaches(r.chosen), any);
  EXPECT_TRUE(r.Chosen().vetted);
  EXPECT_TRUE(r.Chosen().refused.empty());
}

TEST(PlanChoiceTest, TheChosenPlanIsTheCheapestThatReachesTheTarget) {
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(TheProbe(), Scan(), AdaptiveParams{}, 50, 10);
  const PlanChoiceResult r = ChoosePlan(truth, ctx, {}, nullptr, std::nullopt);
  // The two-stage plan, six rasters (x and y at three overlaps) and mixtures of them.
  ASSERT_NE(Find(r, "two_stage"), nullptr);
  for (const char* name : {"raster_x_o20",
                           "raster_x_o40",
                           "raster_x_o60",
                           "raster_y_o20",
                           "raster_y_o40",
                           "raster_y_o60"})
    EXPECT_NE(Find(r, name), nullptr) << name;
  ExpectCheapestReaching(r);
  EXPECT_LE(r.Chosen().plan.predicted_time_s, Find(r, "two_stage")->plan.predicted_time_s + 1e-9);
  // One reference set: no candidate covers more cells than it holds.
  for (size_t i = 0; i < r.candidates.size(); ++i) EXPECT_LE(r.Fraction(i), 1.0);
}

TEST(PlanChoiceTest, OnAFlatPlateTheChosenPlanIsNoDearerThanAnyRaster) {
  const RayCaster truth(Plate());
  robot::ScanParams scan = Scan();
  scan.region_min = {-60, -25};
  scan.region_max = {60, 25};
  const PlanningContext ctx = MakeContext(TheProbe(), scan, AdaptiveParams{}, 10, 10);
  const PlanChoiceResult r = ChoosePlan(truth, ctx, {}, nullptr, std::nullopt);
  ExpectCheapestReaching(r);
  EXPECT_TRUE(r.Reaches(r.chosen));
  EXPECT_LE(r.Chosen().plan.predicted_time_s, Find(r, "two_stage")->plan.predicted_time_s + 1e-9);
  // Every raster covers the plate too, so the choice was among real alternatives.
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    if (r.candidates[i].name.rfind("raster_", 0) != 0) continue;
    EXPECT_TRUE(r.Reaches(i)) << r.candidates[i].name;
  }
  // Each raster pass at the sensor's top rate (a flat pass's window is a
  // narrow band of rows) and the scan's 0.5 mm spacing: faster than the scene's 100 Hz.
  const PlanCandidate* x = Find(r, "raster_x_o20");
  ASSERT_NE(x, nullptr);
  EXPECT_TRUE(r.Reaches(x - r.candidates.data()));
  for (const auto& p : x->plan.passes) {
    EXPECT_DOUBLE_EQ(p.frame_rate_hz, TheProbe().timing.max_fps);
    EXPECT_NEAR(p.speed_mm_s / p.frame_rate_hz, scan.speed_mm_s / scan.frame_rate_hz, 1e-9);
  }
  // The band across the passes (50 mm) fits one raster line along x: no mixture adds anything.
  EXPECT_EQ(x->plan.passes.size(), 1u);
  EXPECT_EQ(Find(r, "raster_x_o20+stage2"), nullptr);
}

TEST(PlanChoiceTest, AMixtureCoversWhatItsRasterMisses) {
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(TheProbe(), Scan(), AdaptiveParams{}, 50, 10);
  const PlanChoiceResult r = ChoosePlan(truth, ctx, {}, nullptr, std::nullopt);
  int missing = 0;
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const PlanCandidate& c = r.candidates[i];
    if (c.name.rfind("raster_", 0) != 0 || c.name.find('+') != std::string::npos) continue;
    if (r.Reaches(i)) continue;
    ++missing;
    const PlanCandidate* mix = Find(r, c.name + "+stage2");
    ASSERT_NE(mix, nullptr) << c.name << " misses cells and has no mixture";
    EXPECT_GT(mix->plan.covered_cells, c.plan.covered_cells);
    EXPECT_GE(mix->plan.covered_cells, ctx.params.target_fraction * r.reference_cells);
    EXPECT_GT(mix->plan.passes.size(), c.plan.passes.size());
    EXPECT_EQ(mix->raster_passes, static_cast<int>(c.plan.passes.size()));
    EXPECT_GT(mix->plan.predicted_time_s, c.plan.predicted_time_s);
  }
  // The wall's foot is missed by the untilted rasters along y (the wall occludes it).
  EXPECT_GT(missing, 0);
  EXPECT_GE(r.Fraction(Find(r, "two_stage") - r.candidates.data()), ctx.params.target_fraction);
}

TEST(PlanChoiceTest, StageOneCellsCountOnlyWhereItsProfilesAreCloseEnough) {
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(TheProbe(), Scan(), AdaptiveParams{}, 50, 10);
  robot::PassSpec coarse = AimedPass(ctx, 10, 150, 0, true, 150, 50, 1);  // 3 mm apart
  robot::PassSpec fine = AimedPass(ctx, 10, 150, 0, true, 50, 100, 1);    // 0.5 mm apart
  int n_coarse = 0, n_fine = 0;
  for (char c : WellSpacedCells(truth, ctx, {coarse})) n_coarse += c;
  for (char c : WellSpacedCells(truth, ctx, {fine})) n_fine += c;
  EXPECT_EQ(n_coarse, 0);
  EXPECT_EQ(n_fine, static_cast<int>(PredictPass(truth, ctx, fine).cells.size()));
  EXPECT_GT(n_fine, 0);
  // Everything covered before stage 2: nothing more is flown.
  const std::vector<char> all(ctx.grid.Size(), 1);
  const PlanChoiceResult r = ChoosePlan(truth, ctx, all, nullptr, std::nullopt);
  EXPECT_EQ(r.pre_covered_cells, ctx.grid.Size());
  EXPECT_TRUE(r.Chosen().plan.passes.empty());
  EXPECT_NEAR(r.Chosen().plan.predicted_time_s, 0, 1e-12);
}

// A flat 120 x 54 mm band where the robot accepts only untilted passes over the region's whole
// length at the scan's standoff (z = 10 + 150): the set cover's 5 mm offsets from the band's edge
// (-27, -22, ..., 3, ...) need two such passes, the raster's one centred line (55 mm wide) one.
struct RasterOnlyCell {
  RayCaster truth{Plate()};
  PlanningContext ctx;
  RasterOnlyCell() {
    robot::ScanParams scan = Scan();
    scan.region_min = {-60, -27};
    scan.region_max = {60, 27};
    ctx = MakeContext(TheProbe(), scan, AdaptiveParams{}, 10, 10);
  }
  static std::string Accept(const robot::PassSpec& p) {
    const bool ok = std::abs(p.tilt_deg) < 1e-9 && std::abs(p.z_mm - 160) < 1e-6 &&
                    std::abs((p.b - p.a).norm() - 120) < 1e-6;
    return ok ? "" : "out of reach";
  }
};

TEST(PlanChoiceTest, WhereARasterIsCheapestItIsChosen) {
  const RasterOnlyCell cell;
  const PlanChoiceResult r = ChoosePlan(cell.truth, cell.ctx, {}, RasterOnlyCell::Accept, {});
  ExpectCheapestReaching(r);
  EXPECT_EQ(r.Chosen().name.rfind("raster_x_", 0), 0u) << r.Chosen().name;
  EXPECT_EQ(r.Chosen().plan.passes.size(), 1u);
  EXPECT_LT(r.Chosen().plan.predicted_time_s, Find(r, "two_stage")->plan.predicted_time_s);
  EXPECT_GT(Find(r, "two_stage")->plan.passes.size(), 1u);
}

TEST(PlanChoiceTest, ARefusedRasterIsNotChosen) {
  // The same cell, and the robot cannot fly the band's centre line either: the raster along x
  // is refused when it is vetted and the next cheapest is flown.
  const RasterOnlyCell cell;
  auto accept = [](const robot::PassSpec& p) {
    return std::abs(p.a.y()) < 1e-6 ? "collides" : RasterOnlyCell::Accept(p);
  };
  const PlanChoiceResult r = ChoosePlan(cell.truth, cell.ctx, {}, accept, {});
  ExpectCheapestReaching(r);
  EXPECT_EQ(Find(r, "raster_x_o20")->refused, "collides");
  EXPECT_EQ(r.Chosen().name.rfind("raster_x_", 0), std::string::npos) << r.Chosen().name;
  for (const auto& p : r.Chosen().plan.passes) EXPECT_EQ(accept(p), "");
}

TEST(PlanChoiceTest, PlanChoiceIsLoadedFromYaml) {
  EXPECT_EQ(AdaptiveParams{}.plan_choice, PlanChoice::kCost);
  EXPECT_EQ(LoadAdaptiveParams(LoadYamlString("plan_choice: two_stage")).plan_choice,
            PlanChoice::kTwoStage);
  EXPECT_THROW(LoadAdaptiveParams(LoadYamlString("plan_choice: cheapest")), Error);
}

}  // namespace
}  // namespace povscan::planner
