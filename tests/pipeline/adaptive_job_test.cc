// A small end-to-end adaptive scan through the real povray binary: stage 1, the occlusion behind
// the wall, stage 2, the merge; it covers what the raster of the same region cannot.

#include "pipeline/adaptive_job.h"

#include <gmock/gmock.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;
const fs::path kConfig = test::SourceDir() / "tests/pipeline/data/small_adaptive.yaml";

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(AdaptiveJobTest, BothStagesCoverWhatTheRasterCannot) {
  const fs::path dir = test::TempDir("adaptive");
  ScanOptions opt;
  opt.progress = false;
  // Given, and recorded as not used: the passes are planned from the scan's own data.
  ScanOptions given = opt;
  given.max_frames = 3;
  given.sync_tcp = true;
  const SceneConfig c = LoadSceneConfig(kConfig);
  const AdaptiveSummary a = RunAdaptiveScan(c, dir / "adaptive", given);
  EXPECT_GE(a.stage1_passes, 2);
  EXPECT_GE(a.holes_found, 1);  // the wall's laser shadow on the floor
  EXPECT_GE(a.supplementary_passes, 1);
  EXPECT_GE(a.stage2_passes, 1);
  EXPECT_GE(a.coverage.Fraction(), 0.99) << a.BriefReport();
  EXPECT_EQ(a.coverage.covered_unscannable, 0u);
  EXPECT_LT(a.errors.rms_mm, 0.1);
  EXPECT_EQ(a.errors.outliers, 0u);
  EXPECT_GT(a.redundant_removed, 0u);
  // The free-space check ran on every merged point, before the redundant ones went.
  EXPECT_TRUE(a.free_space.ran);
  EXPECT_EQ(a.free_space.checked, a.points_merged);
  EXPECT_TRUE(a.free_space.judged);
  EXPECT_EQ(a.points + a.free_space.rejected + a.redundant_removed, a.points_merged);
  // Every merged point is compared with the truth too (as a raster's cloud is, none removed).
  EXPECT_LT(a.errors_every_point.rms_mm, 0.1);
  EXPECT_GT(a.errors_every_point.rms_mm, 0);
  EXPECT_NE(a.errors_every_point.rms_mm, a.errors.rms_mm);
  EXPECT_EQ(cloud::ReadPly(dir / "adaptive" / "cloud.ply").size(), a.points);
  EXPECT_GT(a.scan_time_s, 0);
  const std::string report = Slurp(dir / "adaptive" / "report.json");
  for (const char* key : {"\"coverage\"",
                          "\"stages\"",
                          "\"passes\"",
                          "\"path_length_mm\"",
                          "\"scan_time_s\"",
                          "\"redundant_removed\"",
                          "\"free_space\"",
                          "\"ground_truth_every_point\""})
    EXPECT_NE(report.find(key), std::string::npos) << key;
  const auto settings = nlohmann::json::parse(report).at("settings");
  ASSERT_EQ(settings.size(), 2u);
  EXPECT_EQ(settings[0], nlohmann::json::parse(R"({"key": "max_frames", "given": "3", "used": "0",
      "note": "an adaptive scan's passes are planned from its own stage-1 data; every frame of them is scanned"})"));
  EXPECT_EQ(settings[1].at("used"), "planned");
  EXPECT_THAT(report, testing::HasSubstr("max_frames 3 is not used"));
  EXPECT_THAT(report, testing::HasSubstr("poses latched is not used"));
  EXPECT_GT(a.frames, 3);
  EXPECT_TRUE(fs::exists(dir / "adaptive" / "plan.yaml"));
  EXPECT_TRUE(fs::exists(dir / "adaptive" / "coverage.png"));
  // The raster of the same region leaves the strip behind the wall unmeasured.
  SceneConfig r = c;
  r.scan.pattern = robot::ScanPattern::kRaster;
  const ReconstructSummary rs = RunScan(r, dir / "raster", opt).reconstruct;
  ASSERT_TRUE(rs.coverage);
  EXPECT_LT(rs.coverage->Fraction(), a.coverage.Fraction() - 0.02);
}

TEST(AdaptiveJobTest, PlanOnlyWritesThePlanAndItsPrediction) {
  const fs::path dir = test::TempDir("plan_only");
  const SceneConfig c = LoadSceneConfig(kConfig);
  for (const auto& [s, pattern] : robot::ScanPatternNames()) {
    const std::string report = PlanOnly(c, pattern, dir / s);
    EXPECT_NE(report.find("\"predicted_coverage\""), std::string::npos) << s;
    EXPECT_NE(report.find(Str("\"strategy\": \"", s, "\"")), std::string::npos) << s;
    EXPECT_TRUE(fs::exists(dir / s / "plan.yaml")) << s;
    EXPECT_TRUE(fs::exists(dir / s / "plan_report.json")) << s;
    // Each pass tells the laser frames it would fly; together they are the plan's.
    const auto j = nlohmann::json::parse(report);
    int frames = 0;
    for (const auto& pass : j.at("pass_details")) {
      EXPECT_GT(pass.at("frames").get<int>(), 0) << s << " " << pass.at("name");
      frames += pass.at("frames").get<int>();
    }
    if (!j.at("pass_details").empty()) {
      EXPECT_EQ(frames, j.at("frames").get<int>()) << s;
    }
  }
}

TEST(AdaptiveJobTest, PlanOnlyReportsThePlanChosenByPredictedCost) {
  const fs::path dir = test::TempDir("plan_choice");
  const SceneConfig c = LoadSceneConfig(kConfig);
  ASSERT_EQ(c.adaptive.plan_choice, planner::PlanChoice::kCost);  // the default
  const auto j = nlohmann::json::parse(PlanOnly(c, robot::ScanPattern::kAdaptive, dir / "cost"));
  const auto& pc = j.at("plan_choice");
  EXPECT_EQ(pc.at("mode"), "cost");
  const auto& cands = pc.at("candidates");
  ASSERT_GE(cands.size(), 7u);  // the two-stage plan and six rasters, perhaps mixtures
  const nlohmann::json* chosen = nullptr;
  for (const auto& k : cands)
    if (k.at("name") == pc.at("chosen")) chosen = &k;
  ASSERT_NE(chosen, nullptr);
  EXPECT_TRUE(chosen->at("reaches_target").get<bool>());
  for (const auto& k : cands) {
    EXPECT_NEAR(
        k.at("predicted_total_s").get<double>(),
        pc.at("stage1_end_s").get<double>() + k.at("predicted_time_after_stage1_s").get<double>(),
        1e-9);
    if (!k.at("reaches_target").get<bool>() || k.at("refused") != "") continue;
    EXPECT_LE(chosen->at("predicted_time_after_stage1_s").get<double>(),
              k.at("predicted_time_after_stage1_s").get<double>() + 1e-9)
        << k.at("name");
  }
  // The passes flown after stage 1 are the chosen candidate's.
  int after = 0;
  for (const auto& pass : j.at("pass_details"))
    after += pass.at("name").get<std::string>().rfind("stage2/", 0) == 0;
  EXPECT_EQ(after, chosen->at("passes").get<int>());
  // plan_choice: two_stage flies the set cover, as the cost choice does when it picks it.
  SceneConfig t = c;
  t.adaptive.plan_choice = planner::PlanChoice::kTwoStage;
  const auto k = nlohmann::json::parse(PlanOnly(t, robot::ScanPattern::kAdaptive, dir / "two"));
  EXPECT_EQ(k.at("plan_choice").at("mode"), "two_stage");
  if (pc.at("chosen") == "two_stage") {
    EXPECT_EQ(Slurp(dir / "cost" / "plan.yaml"), Slurp(dir / "two" / "plan.yaml"));
  }
}

TEST(CompareStrategiesTest, VerdictsNameTheCheapestRasterWithTheAdaptiveCoverage) {
  auto row = [](const char* name, double time_s, double coverage) {
    StrategyRow r;
    r.name = name;
    r.time_s = time_s;
    r.coverage = coverage;
    return r;
  };
  std::vector<StrategyRow> rows{row("raster_y_o20", 5, 0.99),
                                row("raster_y_o40", 6, 0.999),
                                row("raster_x_o20", 4, 1.0),
                                row("raster_x_o40", 3.9, 0.995),  // cheaper, but covers less
                                row("spiral", 2, 1.0),            // not a raster
                                row("adaptive", 3, 0.998)};
  StrategyTables t = TabulateStrategies(rows, robot::PassAxis::kY);
  EXPECT_THAT(t.markdown,
              testing::HasSubstr("Rasters along y: the cheapest reaching the adaptive coverage "
                                 "(99.80 %) is raster_y_o40, 6.00 s; adaptive takes 3.00 s = "
                                 "50.00 % of it."));
  EXPECT_THAT(t.markdown,
              testing::HasSubstr("Rasters in either direction: the cheapest reaching the adaptive "
                                 "coverage (99.80 %) is raster_x_o20, 4.00 s; adaptive takes "
                                 "3.00 s = 75.00 % of it."));
  EXPECT_EQ(std::count(t.csv.begin(), t.csv.end(), '\n'), 7);  // header and six rows
  rows.back().coverage = 1.0;
  t = TabulateStrategies(rows, robot::PassAxis::kY);
  EXPECT_THAT(t.markdown,
              testing::HasSubstr("Rasters along y: none reaches the adaptive coverage (100.00 %); "
                                 "the best covers 99.90 %."));
  EXPECT_THAT(t.markdown, testing::HasSubstr("is raster_x_o20, 4.00 s"));
  rows.pop_back();
  EXPECT_THROW(TabulateStrategies(rows, robot::PassAxis::kY), Error);
}

}  // namespace
}  // namespace povscan::pipeline
