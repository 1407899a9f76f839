// The material study: its file's refusals, and a small study end to end through povray.

#include "pipeline/material_study.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "pipeline/scene_config.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

// A study file in `dir` holding `body` under `material_study:` on the small probe.
fs::path StudyFile(const fs::path& dir, const std::string& body) {
  const fs::path file = dir / "study.yaml";
  std::ofstream(file) << "material_study:\n  probe: "
                      << (test::SourceDir() / "tests/pipeline/data/small_probe.yaml").string()
                      << "\n"
                      << body;
  return file;
}

std::string Refusal(const std::string& body) {
  const auto dir = test::TempDir("refusal");
  const auto file = StudyFile(dir, body);
  const std::string m = test::ErrorOf([&] { RunMaterialStudy(file, dir / "out"); });
  EXPECT_FALSE(fs::exists(dir / "out")) << "rendered before refusing: " << body;
  return m;
}

TEST(MaterialStudyTest, BadFilesAreRefusedByKeyBeforeRendering) {
  EXPECT_NE(Refusal("  sweeps: { gloss: [1] }\n").find("gloss"), std::string::npos);
  EXPECT_NE(Refusal("  sweeps: { reflection: [1.5] }\n").find("study.yaml:3"), std::string::npos);
  EXPECT_NE(Refusal("  sweeps: { roughness: [0] }\n").find("roughness"), std::string::npos);
  EXPECT_NE(Refusal("  base: { wall_angle_deg: 5 }\n").find("wall_angle_deg"), std::string::npos);
  EXPECT_NE(Refusal("  noise: loud\n").find("loud"), std::string::npos);
  EXPECT_NE(Refusal("  frames: 0\n").find("frames"), std::string::npos);
  EXPECT_NE(Refusal("  colour: red\n").find("colour"), std::string::npos);
  EXPECT_NE(Refusal("  extractors: [gaussian, gaussian]\n").find("listed twice"),
            std::string::npos);
  EXPECT_NE(Refusal("  target: { foot_x_mm: 60 }\n").find("must stand on the plate"),
            std::string::npos);
  // A swept or base angle at which the default wall (25 mm high) would lean off its plate.
  const std::string swept = Refusal("  sweeps: { specular: [0], wall_angle_deg: [60, 30] }\n");
  EXPECT_NE(swept.find("must stand on the plate"), std::string::npos) << swept;
  EXPECT_NE(swept.find("study.yaml:3"), std::string::npos) << swept;
  EXPECT_NE(Refusal("  base: { wall_angle_deg: 30 }\n").find("must stand on the plate"),
            std::string::npos);
  // 1000 frames x 2 cameras x 7 extractors x 2 settings x 6 conditions: 168 000 extractions
  // against the default 50 000, refused naming the key and the flag that raises it.
  const std::string huge = Refusal("  frames: 1000\n  sweeps: { specular: [0, 1, 2, 3, 4] }\n");
  EXPECT_NE(huge.find("material_study.frames"), std::string::npos) << huge;
  EXPECT_NE(huge.find("--limit"), std::string::npos) << huge;
}

std::vector<std::string> Lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// Two conditions on the small probe: the polished steel corner, and the same without its mirror
// term. Only the mirror makes ghosts; the rows repeat what each reconstruction's report says.
TEST(MaterialStudyTest, SmallStudyFindsGhostsOnlyWhereTheSurfaceMirrors) {
  const auto dir = test::TempDir("study");
  const auto file = StudyFile(dir,
                              "  noise: none\n  frames: 3\n  sweeps: { reflection: [0] }\n"
                              "  extractors: [cog, gaussian]\n");
  const auto rows = RunMaterialStudy(file, dir / "out");
  ASSERT_EQ(rows.size(), 8u);  // 2 conditions x 2 extractors x 2 settings
  auto find = [&](const std::string& axis, const std::string& ex, bool robust) {
    for (const auto& r : rows)
      if (r.axis == axis && r.extractor == ex && r.robust == robust) return r;
    ADD_FAILURE() << "no row " << axis << " " << ex << " " << robust;
    return MaterialStudyRow{};
  };
  for (const char* ex : {"cog", "gaussian"}) {
    const auto shiny = find("base", ex, false), matte = find("reflection", ex, false);
    EXPECT_EQ(shiny.condition.reflection, 0.6);
    EXPECT_EQ(matte.condition.reflection, 0);
    EXPECT_GT(shiny.truth_valid, 0u);
    EXPECT_EQ(shiny.truth_valid, matte.truth_valid);  // the same geometry, the same truth
    EXPECT_GT(shiny.ghost_rate, 0) << ex;             // the wall mirrors the floor's stripe
    EXPECT_EQ(matte.ghost_rate, 0) << ex;
    // Robust, the mirror-free corner is accurate; the ghosts keep the shiny one far from it.
    const auto shiny_robust = find("base", ex, true), matte_robust = find("reflection", ex, true);
    EXPECT_GT(shiny_robust.rms_mm, 10 * matte_robust.rms_mm) << ex;
    // The robust reconstruction keeps no more false detections than the plain one.
    EXPECT_LE(shiny_robust.false_rate, shiny.false_rate) << ex;
    EXPECT_LE(matte_robust.false_rate, matte.false_rate) << ex;
    EXPECT_TRUE(std::isnan(shiny.precision));
  }
  // The last row reconstructed each condition folder last: its report holds the same figures.
  const auto& last = rows.back();
  std::ifstream in(dir / "out/conditions" / last.name / "report.json");
  const auto report = nlohmann::json::parse(in);
  EXPECT_EQ(report.at("points").get<size_t>(), last.points);
  EXPECT_DOUBLE_EQ(report.at("ground_truth").at("rms_mm").get<double>(), last.rms_mm);
  // Each condition's scene file is a scene povscan scan loads.
  const auto scene = LoadSceneConfig(dir / "out/conditions/reflection_0/scene.yaml");
  EXPECT_EQ(scene.workpiece.PartMaterial(0).reflection, 0);
  const auto csv = Lines(dir / "out/material_study.csv");
  ASSERT_EQ(csv.size(), 9u);
  EXPECT_EQ(csv[0].substr(0, 15), "axis,condition,");
  for (const char* f : {"material_study.md",
                        "study_false_rate_vs_reflection.png",
                        "study_dropout_rate_vs_reflection.png",
                        "study_rms_mm_vs_reflection.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

}  // namespace
}  // namespace povscan::pipeline
