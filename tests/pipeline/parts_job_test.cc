// Random moulds as scene files, the strategies' verdicts and the parts study's tables (#18 s.4).

#include "pipeline/parts_job.h"

#include <gmock/gmock.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "core/error.h"
#include "core/ray_caster.h"
#include "parts/random_mould.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/files.h"
#include "pipeline/scene_config.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

std::string PartsText(const std::string& extra_scene = "", const std::string& extra_ranges = "") {
  return Str("random_moulds: { count: 2, seed: 40, features: [2, 4]",
             extra_ranges,
             " }\nscene:\n  probe: ",
             (test::SourceDir() / "examples/probes/paper_probe.yaml").string(),
             "\n  scan: { pattern: raster, standoff: 140, speed: 50, frame_rate: 100",
             extra_scene,
             " }\n");
}

fs::path WriteParts(const fs::path& dir, const std::string& text) {
  fs::create_directories(dir);
  WriteText(dir / "parts.yaml", text);
  return dir / "parts.yaml";
}

// The one random mould that `ranges` (inside random_moulds' braces, count 1) draws, as a scene.
SceneConfig OnePart(const fs::path& dir, const std::string& ranges) {
  const std::string text =
      Str("random_moulds: { count: 1, ",
          ranges,
          " }\nscene:\n  probe: ",
          (test::SourceDir() / "examples/probes/paper_probe.yaml").string(),
          "\n  scan: { pattern: raster, standoff: 140, speed: 50, frame_rate: 100 }\n");
  return LoadSceneConfig(MakeParts(WriteParts(dir, text), dir / "out").at(0));
}

// `povscan plan --strategy adaptive` of c into dir: its plan_report.json.
nlohmann::json AdaptivePlanReport(const SceneConfig& c, const fs::path& dir) {
  PlanOnly(c, robot::ScanPattern::kAdaptive, dir);
  return nlohmann::json::parse(ReadText(dir / "plan_report.json"));
}

TEST(PartsJobTest, ScenesAreTheGeneratorsParts) {
  const fs::path dir = test::TempDir("parts");
  const auto scenes = MakeParts(WriteParts(dir, PartsText()), dir / "out");
  ASSERT_EQ(scenes.size(), 2u);
  EXPECT_TRUE(fs::exists(dir / "out/parts.md"));
  for (int k = 0; k < 2; ++k) {
    const SceneConfig c = LoadSceneConfig(scenes[k]);
    parts::RandomMouldParams p;
    p.features = {2, 4};
    const parts::RandomMould m = parts::MakeRandomMould(p, 40 + k);
    EXPECT_EQ(c.workpiece.parts.size(), 1 + m.meshes.size());
    EXPECT_NEAR(c.scan.region_min.x(), m.region_min.x(), 1e-4);
    EXPECT_NEAR(c.scan.region_max.y(), m.region_max.y(), 1e-4);
    EXPECT_EQ(c.scan.speed_mm_s, 50);
    // The scene's surface is the generator's, to the STL's float precision.
    const RayCaster from_file(c.workpiece), made(m.ToWorkpiece());
    for (double x = m.region_min.x(); x < m.region_max.x(); x += 3.1)
      for (double y = m.region_min.y(); y < m.region_max.y(); y += 3.1) {
        const auto a = from_file.Cast({x, y, 500}, {0, 0, -1});
        const auto b = made.Cast({x, y, 500}, {0, 0, -1});
        ASSERT_TRUE(a && b);
        EXPECT_NEAR(a->p_W.z(), b->p_W.z(), 1e-3) << x << ", " << y;
      }
  }
}

TEST(PartsJobTest, RefusesWhatEachPartSets) {
  const fs::path dir = test::TempDir("parts_bad");
  auto refused = [&](const std::string& text, const std::string& what) {
    try {
      MakeParts(WriteParts(dir, text), dir / "out");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), testing::HasSubstr(what));
    }
  };
  refused(PartsText(", region: { min: [0, 0], max: [1, 1] }"), "its own scan region");
  refused(PartsText() + "  workpiece: { parts: [] }\n", "its own workpiece");
  refused(PartsText("", ", holes: 3"), "holes");
  refused("random_moulds: {}\n", "scene");
  refused(PartsText(", pass_overlap: 7"), "scan.pass_overlap");  // checked as any scene file
}

StrategyRow Row(const char* name, double time_s, double coverage, double rms) {
  StrategyRow r;
  r.name = name;
  r.time_s = time_s;
  r.coverage = coverage;
  r.rms = rms;
  return r;
}

TEST(PartsJobTest, VerdictsHoldTheAdaptiveRowAgainstTheRasters) {
  std::vector<StrategyRow> rows{Row("raster_y_o20", 5, 0.990, 0.002),
                                Row("raster_x_o20", 4, 0.997, 0.004),
                                Row("raster_x_o40", 3, 0.999, 0.001),
                                Row("spiral", 1, 1.0, 0.0),
                                Row("adaptive", 2.5, 0.996, 0.003)};
  StrategyVerdict v = JudgeStrategies(rows, robot::PassAxis::kY);
  ASSERT_TRUE(v.cheapest_any);
  EXPECT_EQ(v.cheapest_any->name, "raster_x_o40");
  EXPECT_FALSE(v.cheapest_along);   // raster_y_o20 covers less
  EXPECT_FALSE(v.CoverageHolds());  // 99.6 % but raster_x_o40 covers 99.9 %
  EXPECT_TRUE(v.TimeHoldsAny());    // 2.5 <= 3
  EXPECT_FALSE(v.TimeHoldsAny(0.7));
  EXPECT_TRUE(v.TimeHoldsAlong());  // no raster along y reaches it
  ASSERT_TRUE(v.RmsHolds());
  EXPECT_FALSE(*v.RmsHolds());  // 0.003 against raster_x_o40's 0.001
  rows[1].coverage = 0.995;     // now no raster reaches 99.6 %: RMS against the best-covering one
  rows[2].coverage = 0.99;
  v = JudgeStrategies(rows, robot::PassAxis::kY);
  EXPECT_TRUE(v.CoverageHolds());
  EXPECT_EQ(v.rms_reference->name, "raster_x_o20");
  EXPECT_TRUE(*v.RmsHolds());
  rows.back().rms = NAN;  // predicted
  EXPECT_FALSE(JudgeStrategies(rows, robot::PassAxis::kY).RmsHolds());
  rows.pop_back();
  EXPECT_THROW(JudgeStrategies(rows, robot::PassAxis::kY), Error);
}

TEST(PartsJobTest, StudyTablesCountTheTargetsHeld) {
  const std::vector<StrategyRow> a{Row("raster_y_o20", 5, 0.990, 0.002),
                                   Row("adaptive", 3, 0.999, 0.001)};
  const std::vector<StrategyRow> b{Row("raster_y_o20", 2, 1.0, 0.002),
                                   Row("adaptive", 3, 0.999, 0.004)};
  const std::vector<PartResult> parts{
      {"s/part_00/scene.yaml", JudgeStrategies(a, robot::PassAxis::kY)},
      {"s/part_01/scene.yaml", JudgeStrategies(b, robot::PassAxis::kY)}};
  const StrategyTables t = TabulatePartsStudy(parts, false);
  EXPECT_THAT(t.markdown, testing::HasSubstr("at least the best raster's: 1 of 2"));
  EXPECT_THAT(
      t.markdown,
      testing::HasSubstr(
          "reaching the adaptive coverage: 1 of 2 (1 of them because no raster reaches it)"));
  EXPECT_THAT(t.markdown, testing::HasSubstr("to the best-covering raster 0.60 / 1.05 / 1.50"));
  EXPECT_THAT(t.markdown,
              testing::HasSubstr("RMS <= that raster's (or the best-covering one's): 1 of 2"));
  EXPECT_THAT(t.markdown, testing::HasSubstr("1.50 / 1.50 / 1.50 (1 part where one does)"));
  EXPECT_THAT(t.markdown, testing::HasSubstr("| part_00 | 99.90 % | 99.00 % | 3.00 | none |"));
  EXPECT_EQ(std::count(t.csv.begin(), t.csv.end(), '\n'), 3);
  EXPECT_THAT(TabulatePartsStudy(parts, true).markdown, testing::HasSubstr("R RMS: not measured"));
}

TEST(PartsJobTest, PredictedRowsAreThoseOfPovscanPlan) {
  const SceneConfig c =
      LoadSceneConfig(test::SourceDir() / "tests/pipeline/data/tiny_compare.yaml");
  const fs::path dir = test::TempDir("predict_rows");
  const std::vector<StrategyRow> rows = PredictStrategies(c, dir);
  ASSERT_EQ(rows.size(), StrategyNames(c).size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].name, StrategyNames(c)[i]);
    EXPECT_TRUE(std::isnan(rows[i].rms));
    EXPECT_GT(rows[i].coverage, 0);
    EXPECT_LE(rows[i].coverage, 1);
    EXPECT_GT(rows[i].time_s, 0);
  }
  EXPECT_THAT(ReadText(dir / "strategies.md"),
              testing::HasSubstr("Predicted on the scene's exact"));
  // The adaptive row is the plan `povscan plan --strategy adaptive` makes.
  PlanOnly(c, robot::ScanPattern::kAdaptive, dir / "plan");
  const auto report = nlohmann::json::parse(ReadText(dir / "plan/plan_report.json"));
  EXPECT_NEAR(rows.back().time_s, report["scan_time_s"].get<double>(), 1e-9);
  EXPECT_EQ(rows.back().frames, report["frames"].get<int>());
}

// parts-study --tabulate: the rows each part's strategies wrote (by compare-strategies --only, or a
// Slurm task each), read back and judged, nothing rendered; a strategy not run is named.
TEST(PartsJobTest, TabulateReadsEachPartsRows) {
  const fs::path dir = test::TempDir("parts_tab");
  const fs::path file = WriteParts(dir, PartsText());
  PartsStudyOptions o;
  o.mode = PartsStudyMode::kTabulate;
  o.scan.progress = false;
  auto refused = [&](const fs::path& parts_file, const std::string& what) {
    try {
      RunPartsStudy(parts_file, dir / "out", o);
      ADD_FAILURE() << "tabulated what is not there";
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), testing::HasSubstr(what));
    }
  };
  refused(file, "no such part: make it first");
  EXPECT_FALSE(fs::exists(dir / "out"));  // --tabulate writes nothing but its tables
  const auto scenes = MakeParts(file, dir / "out");
  refused(file, "strategy 'raster_y_o20' has not been run");
  // Another parts file's parts are not this one's: neither tabulated nor written over.
  const std::string other = std::regex_replace(PartsText(), std::regex("seed: 40"), "seed: 9");
  const fs::path other_file = WriteParts(dir / "other", other);
  refused(other_file, "holds another part than");
  EXPECT_THROW(MakeParts(other_file, dir / "out"), Error);
  for (const auto& scene : scenes)
    for (const std::string& name : StrategyNames(LoadSceneConfig(scene))) {
      const bool adaptive = name == "adaptive";
      const fs::path row = scene.parent_path() / "compare" / name / "strategy_row.json";
      fs::create_directories(row.parent_path());
      WriteText(row,
                Str("{\"name\": \"",
                    name,
                    "\", \"passes\": 2, \"frames\": 100, \"points\": 5, ",
                    "\"path_mm\": 100, \"time_s\": ",
                    adaptive ? 2 : 4,
                    ", \"coverage\": ",
                    adaptive ? 0.999 : 0.99,
                    ", \"rms_mm\": ",
                    adaptive ? 0.003 : 0.002,
                    ", \"rms_every_point_mm\": 0.002}"));
    }
  const std::string md = RunPartsStudy(file, dir / "out", o);
  EXPECT_THAT(md, testing::HasSubstr("tabulated from each part's compare/ folder"));
  EXPECT_THAT(md, testing::HasSubstr("at least the best raster's: 2 of 2"));
  EXPECT_THAT(md,
              testing::HasSubstr("reaching the adaptive coverage: 2 of 2 (2 of them because no "
                                 "raster reaches it)"));
  EXPECT_THAT(md,
              testing::HasSubstr("R RMS <= that raster's (or the best-covering one's): 0 of 2 "
                                 "(over every merged adaptive point, before redundant ones "
                                 "are removed: 2 of 2)"));
  const std::string csv = ReadText(dir / "out/parts_study.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header and two parts
}

// adaptive.repair_rounds: after stage 2, passes over what no pass has measured (beyond the paper),
// on a random mould whose drafted flanks stage 2 misses on the height map. (On the profile mesh it
// misses less: there the gain is 0.2 points in a release build, 0.03 in the sanitizer build.)
TEST(PartsJobTest, RepairRoundsMeasureWhatStage2Left) {
  const fs::path dir = test::TempDir("parts_repair");
  SceneConfig c = OnePart(dir, "seed: 40, size_mm: [60, 70], features: [3, 4]");
  c.adaptive.stage2_model = planner::Stage2Model::kHeightMap;
  auto plan = [&](int rounds, const std::string& name) {
    c.adaptive.repair_rounds = rounds;
    return AdaptivePlanReport(c, dir / name);
  };
  const auto without = plan(0, "r0"), with = plan(1, "r1");
  int repairs = 0;
  for (const auto& p : with["pass_details"])
    repairs += p["name"].get<std::string>().rfind("stage2/repair0_", 0) == 0;
  EXPECT_GE(repairs, 1);
  EXPECT_EQ(with["passes"].get<int>(), without["passes"].get<int>() + repairs);
  EXPECT_GT(with["predicted_scannable_coverage"].get<double>(),
            without["predicted_scannable_coverage"].get<double>() + 0.001);
  EXPECT_GT(with["scan_time_s"].get<double>(), without["scan_time_s"].get<double>());
}

// Stage 2 on the mesh of stage 1's profiles (planner/profile_mesh.h) against the height map, on
// a part whose features are all drafted 8-12 deg: the height map takes a flank cell for a flat
// step that a vertical pass sees, the profiles keep its slope, so their plan covers more of the
// scannable cells (predicted on the exact geometry).
TEST(PartsJobTest, Stage2OnStage1sProfilesCoversMoreOfTheDraftedFlanks) {
  const fs::path dir = test::TempDir("parts_profiles");
  SceneConfig c = OnePart(dir,
                          "seed: 41, size_mm: [70, 80], features: [3, 4], draft_deg: [8, 12], "
                          "kinds: [boss, rib, wall]");
  auto coverage = [&](planner::Stage2Model model, const std::string& name) {
    c.adaptive.stage2_model = model;
    return AdaptivePlanReport(c, dir / name)["predicted_scannable_coverage"].get<double>();
  };
  const double map = coverage(planner::Stage2Model::kHeightMap, "map");
  const double profiles = coverage(planner::Stage2Model::kProfileMesh, "profiles");
  EXPECT_GT(profiles, map + 0.003) << map;
  EXPECT_GE(profiles, 0.995);  // #18's coverage target
}

}  // namespace
}  // namespace povscan::pipeline
