// The adaptive planner's and the coverage measure's predicted sizes, and their refusals.

#include "planner/adaptive_size.h"

#include <gmock/gmock.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "planner/coverage.h"
#include "planner/plan_choice.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"
#include "tests/test_utilities/paper_probe.h"
#include "tests/test_utilities/step_block.h"

namespace povscan::planner {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

using test::ErrorOf;

using test::StepBlock;

robot::ScanParams Scan(const std::string& sources = "scan: {}\nadaptive: {}\n") {
  robot::ScanParams s = test::StepBlockScan();
  s.budget.sources = KeySources(LoadYamlString(sources, "s.yaml"));
  return s;
}

TEST(AdaptiveSizeTest, Stage2CandidatesAreCountedExactly) {
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  AdaptiveParams coarse;  // few, cheap candidates
  coarse.cell_mm = 4;
  coarse.tilt_step_deg = 15;
  coarse.offset_step_mm = 7;
  for (Stage2Directions dirs : {Stage2Directions::kBoth, Stage2Directions::kScan}) {
    coarse.stage2_directions = dirs;
    const PlanningContext ctx = MakeContext(probe, Scan(), coarse, 50, 10);
    const CoverPlan plan = PlanStage2(truth, ctx, nullptr);
    EXPECT_EQ(PredictAdaptiveSize(ctx).stage2_candidates, plan.candidates)
        << NameOf(Stage2DirectionsNames(), dirs);
    EXPECT_EQ(PredictAdaptiveSize(ctx).grid_cells, ctx.grid.Size());
    EXPECT_EQ(PredictAdaptiveSize(ctx).stage1_grid_cells, Stage1Grid(ctx).Size());
  }
}

// The plan choice predicts every pass of its rasters: counted exactly with plan_choice: cost,
// their rays added, and refused past the passes limit before any is predicted.
TEST(AdaptiveSizeTest, ThePlanChoicesRastersAreCountedAndChecked) {
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  AdaptiveParams a;
  const PlanningContext cost = MakeContext(probe, Scan(), a, 50, 10);
  a.plan_choice = PlanChoice::kTwoStage;
  const PlanningContext two = MakeContext(probe, Scan(), a, 50, 10);
  int passes = 0;
  for (int along : CandidateAxes(cost))
    for (double overlap : kRasterOverlaps)
      passes += static_cast<int>(RasterCandidate(truth, cost, along, overlap, nullptr).size());
  const AdaptiveSize with = PredictAdaptiveSize(cost), without = PredictAdaptiveSize(two);
  EXPECT_EQ(with.raster_passes, passes);
  EXPECT_EQ(without.raster_passes, 0);
  EXPECT_GT(with.ray_casts, without.ray_casts);
  EXPECT_EQ(with.stage2_candidates, without.stage2_candidates);
  // Rasters whatever the file's own pattern (compare-strategies sizes a spiral file's choice too).
  robot::ScanParams spiral = Scan();
  spiral.pattern = robot::ScanPattern::kSpiral;
  EXPECT_EQ(PredictAdaptiveSize(MakeContext(probe, spiral, AdaptiveParams{}, 50, 10)).raster_passes,
            passes);
  // A passes limit that stage 1 fits but the rasters do not: refused with the choice, not without.
  ASSERT_LT(with.stage1_passes, with.raster_passes);
  PlanningContext tight = cost;
  tight.scan.budget.limits.passes = with.raster_passes - 1;
  EXPECT_THAT(ErrorOf([&] { CheckAdaptiveSize(tight); }),
              AllOf(HasSubstr("passes"), HasSubstr("more than the limit of")));
  tight.params.plan_choice = PlanChoice::kTwoStage;
  EXPECT_NO_THROW(CheckAdaptiveSize(tight));
}

TEST(AdaptiveSizeTest, Stage1PassesAreBoundedEvenIfNothingIsDetected) {
  const Probe probe = test::PaperProbe();
  for (double width : {90.0, 400.0}) {
    robot::ScanParams s = Scan();
    s.region_max.x() = s.region_min.x() + width;
    const PlanningContext ctx = MakeContext(probe, s, AdaptiveParams{}, 50, 10);
    const PlanningContext c1 = WithPassAxis(ctx, 1);
    // The slowest advance: every pass detects nothing beyond the previous one's start.
    int passes = 0;
    double prev = 0;
    for (int i = 0;; ++i) {
      const auto p = Stage1Pass(c1, i, i ? std::optional<double>(prev - 1e3) : std::nullopt, prev);
      if (!p) break;
      ++passes;
      prev = p->a.x();
    }
    PlanningContext along_y = ctx;
    along_y.params.stage1_direction = Stage1Direction::kY;
    EXPECT_LE(passes, PredictAdaptiveSize(along_y).stage1_passes) << width;
    EXPECT_GT(passes, 0);
  }
}

struct Hostile {
  const char* key;
  void (*set)(AdaptiveParams*, robot::ScanParams*);
};

const Hostile kHostile[] = {
    {"adaptive.tilt_step_deg",
     [](AdaptiveParams* a, robot::ScanParams*) { a->tilt_step_deg = 1e-9; }},
    {"adaptive.tilt_step_deg",
     [](AdaptiveParams* a, robot::ScanParams*) { a->tilt_step_deg = 5e-324; }},
    {"adaptive.offset_step_mm",
     [](AdaptiveParams* a, robot::ScanParams*) { a->offset_step_mm = 1e-7; }},
    {"adaptive.standoffs",
     [](AdaptiveParams* a, robot::ScanParams*) { a->standoffs.assign(30000, 150); }},
    {"adaptive.stage1_speed",
     [](AdaptiveParams* a, robot::ScanParams*) { a->stage1_speed_mm_s = 1e-9; }},
    {"adaptive.stage1_frame_rate",
     [](AdaptiveParams* a, robot::ScanParams*) { a->stage1_frame_rate_hz = 1e9; }},
    {"scan.speed", [](AdaptiveParams*, robot::ScanParams* s) { s->speed_mm_s = 1e-9; }},
    {"scan.frame_rate", [](AdaptiveParams*, robot::ScanParams* s) { s->frame_rate_hz = 1e12; }},
    {"scan.acceleration",
     [](AdaptiveParams*, robot::ScanParams* s) { s->acceleration_mm_s2 = 1e-12; }},
    {"adaptive.cell_mm", [](AdaptiveParams* a, robot::ScanParams*) { a->cell_mm = 0.05; }},
    {"scan.region",
     [](AdaptiveParams*, robot::ScanParams* s) {
       s->region_min = {-5000, -40};  // 10 m long: the cover table would take 5 GB
       s->region_max = {5000, 40};
     }},
};

TEST(AdaptiveSizeTest, EverySizeDrivingKeyIsRefusedBeforeStage1) {
  const Probe probe = test::PaperProbe();
  for (const Hostile& h : kHostile) {
    AdaptiveParams a;
    robot::ScanParams s = Scan();
    h.set(&a, &s);
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = ErrorOf([&] { CheckAdaptiveSize(MakeContext(probe, s, a, 50, 10)); });
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_THAT(e, HasSubstr(std::string("key '") + h.key + "'")) << e;
    EXPECT_THAT(e, HasSubstr("more than the limit of")) << e;
    EXPECT_LT(secs, 5) << h.key;
  }
}

TEST(AdaptiveSizeTest, Stage2RatesAreNamedWhereTheFileSetsThem) {
  const Probe probe = test::PaperProbe();
  AdaptiveParams a;
  a.stage2_speed_mm_s = 1e-9;
  const robot::ScanParams s = Scan("scan: {}\nadaptive:\n  stage2_speed: 1e-9\n");
  EXPECT_THAT(ErrorOf([&] { CheckAdaptiveSize(MakeContext(probe, s, a, 50, 10)); }),
              HasSubstr("s.yaml:3 key 'adaptive.stage2_speed'"));
}

TEST(AdaptiveSizeTest, ThePlanningGridIsRefusedBeforeItIsBuilt) {
  const Probe probe = test::PaperProbe();
  AdaptiveParams a;
  a.cell_mm = 1e-4;  // 7.2e11 cells
  EXPECT_THAT(ErrorOf([&] { MakeContext(probe, Scan(), a, 50, 10); }),
              HasSubstr("key 'adaptive.cell_mm'"));
  robot::ScanParams huge = Scan();
  huge.region_min = {-1e7, -1e7};
  huge.region_max = {1e7, 1e7};
  EXPECT_THAT(ErrorOf([&] { MakeContext(probe, huge, AdaptiveParams{}, 50, 10); }),
              HasSubstr("key 'scan.region'"));
  // Grid::Over itself never overflows its int indices.
  EXPECT_THAT(ErrorOf([] {
                Grid::Over({0, 0}, {1e6, 1e6}, {1e-3, 1e-3});
              }),
              HasSubstr("do not fit one grid"));
}

TEST(AdaptiveSizeTest, ThePlanOfChosenPassesIsChecked) {
  const Probe probe = test::PaperProbe();
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  robot::PassSpec p = AimedPass(ctx, 0, 150, 0, true, 1e-6, 100, 2);
  EXPECT_THAT(ErrorOf([&] { CheckPassesSize(ctx, {p}, std::nullopt); }),
              HasSubstr("key 'scan.speed'"));
  p.stage = 1;
  EXPECT_THAT(ErrorOf([&] { CheckPassesSize(ctx, {p}, std::nullopt); }),
              HasSubstr("key 'adaptive.stage1_speed'"));
}

TEST(CoverageSizeTest, SamplesAreCountedExactlyAndRefusedPastTheLimit) {
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  CoverageParams prm;
  prm.sample_step_mm = 2;
  const auto samples = SampleScannableSurface(truth, probe, {-30, -40}, {60, 40}, 150, prm);
  EXPECT_EQ(PredictCoverageSize({-30, -40}, {60, 40}, prm, 2).samples, samples.size());
  WorkBudget b;
  b.sources = KeySources(LoadYamlString("coverage: { sample_step_mm: 1e-5 }\n", "s.yaml"));
  prm.sample_step_mm = 1e-5;
  EXPECT_THAT(ErrorOf([&] {
                SampleScannableSurface(truth, probe, {-30, -40}, {60, 40}, 150, prm, b);
              }),
              HasSubstr("s.yaml:1 key 'coverage.sample_step_mm'"));
  prm = CoverageParams{};
  prm.tilt_step_deg = 1e-9;
  EXPECT_THAT(ErrorOf([&] {
                SampleScannableSurface(truth, probe, {-30, -40}, {60, 40}, 150, prm, b);
              }),
              HasSubstr("key 'coverage.tilt_step_deg'"));
}

TEST(CoverageSizeTest, TheMapStaysWithin4096Pixels) {
  // 0.01 mm samples would have drawn 200 px per sample: a 6e11-pixel image for 1 cm.
  std::vector<SurfaceSample> samples;
  for (int i = 0; i < 1000; ++i)
    for (int j = 0; j < 20; ++j) {
      SurfaceSample s;
      s.p = {i * 0.01, j * 0.01, 0};
      s.scannable = s.covered = (i + j) % 2;
      samples.push_back(s);
    }
  const auto png = std::filesystem::temp_directory_path() / "povscan_coverage_map_test.png";
  WriteCoverageMap(samples, 0.01, png);
  const cv::Mat img = cv::imread(png.string());
  EXPECT_LE(img.cols, 4096);
  EXPECT_GE(img.cols, 1000);  // every sample still a pixel
  std::filesystem::remove(png);
}

}  // namespace
}  // namespace povscan::planner
