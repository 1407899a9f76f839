#include "pipeline/scene_config.h"

#include <gmock/gmock.h>

#include <fstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string ErrorOf(const std::string& yaml) {
  const auto dir = test::TempDir("cfg");
  std::ofstream(dir / "scene.yaml") << yaml;
  try {
    LoadSceneConfig(dir / "scene.yaml");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return "";
}

const char* kGood = R"(workpiece:
  parts:
    - box: { min: [0, 0, 0], max: [10, 10, 10] }
probe: PROBE
scan:
  region: { min: [0, 0], max: [10, 10] }
  standoff: 150
)";

std::string Good() {
  std::string s = kGood;
  s.replace(s.find("PROBE"), 5, (test::SourceDir() / "examples/probes/paper_probe.yaml").string());
  return s;
}

TEST(SceneConfigTest, TextLoadsLikeAFileAndCarriesTheBudget) {
  // Relative paths resolve against the name's folder, as for a file.
  std::string text = Good();
  text.replace(text.find("probe: ") + 7,
               (test::SourceDir() / "examples/probes/paper_probe.yaml").string().size(),
               "probes/paper_probe.yaml");
  WorkLimits limits;
  limits.frames = 123;
  const SceneConfig c =
      LoadSceneConfigText(text, test::SourceDir() / "examples" / "text.yaml", limits);
  EXPECT_EQ(c.probe.cameras.size(), 2u);
  EXPECT_EQ(c.scan.budget.limits.frames, 123);
  const std::string where = (test::SourceDir() / "examples" / "text.yaml").string();
  EXPECT_EQ(c.scan.budget.sources.Of("scan.standoff"), where + ":7 key 'scan.standoff'");
  EXPECT_EQ(c.scan.budget.sources.Of("scan.speed"), where + " key 'scan.speed' (default)");
  EXPECT_THAT(
      [&] {
        try {
          LoadSceneConfigText("workpiece: [", "/tmp/bad.yaml");
        } catch (const Error& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      HasSubstr("/tmp/bad.yaml:"));
}

TEST(SceneConfigTest, ExamplesLoad) {
  for (const char* f : {"step_block.yaml", "pocket_mould.yaml", "sphere_on_plate.yaml"}) {
    const SceneConfig c = LoadSceneConfig(test::SourceDir() / "examples" / f);
    EXPECT_FALSE(c.workpiece.parts.empty()) << f;
    EXPECT_EQ(c.probe.cameras.size(), 2u) << f;
  }
  // The material examples (docs/materials.md): every part shiny; only the pocket mirrors.
  const SceneConfig shiny = LoadSceneConfig(test::SourceDir() / "examples/shiny_pocket.yaml");
  const SceneConfig brushed =
      LoadSceneConfig(test::SourceDir() / "examples/brushed_step_block.yaml");
  EXPECT_TRUE(shiny.workpiece.Reflects());
  EXPECT_FALSE(brushed.workpiece.Reflects());
  for (const Workpiece* w : {&shiny.workpiece, &brushed.workpiece}) {
    ASSERT_EQ(w->materials.size(), w->parts.size());
    for (const Material& m : w->materials) EXPECT_GT(m.specular, 0);
  }
  // The painted step block: Lambertian, its albedo a checker between 0.2 and 0.8.
  const SceneConfig painted =
      LoadSceneConfig(test::SourceDir() / "examples/painted_step_block.yaml");
  EXPECT_FALSE(painted.workpiece.UniformLambertian());
  for (const Material& m : painted.workpiece.materials) {
    EXPECT_TRUE(m.Lambertian());
    EXPECT_EQ(m.texture.pattern, AlbedoPattern::kChecker);
  }
  EXPECT_DOUBLE_EQ(painted.workpiece.PeakResponse(), 0.8);
}

// The robust reconstruction is on unless the scene turns it off; its keys are checked.
TEST(SceneConfigTest, RobustBlockLoadsAndIsStrict) {
  const auto load = [](const std::string& text) {
    return LoadSceneConfigText(text, test::SourceDir() / "examples" / "text.yaml");
  };
  EXPECT_TRUE(load(Good()).robust.enabled);
  EXPECT_FALSE(load(Good() + "robust: false\n").robust.enabled);
  const SceneConfig c = load(Good() +
                             "robust: { quality: { max_asymmetry: 0.3 }, two_camera: { "
                             "tolerance_px: 2 }, write_rejected: false }\n");
  EXPECT_TRUE(c.robust.enabled);
  EXPECT_EQ(c.robust.quality.max_asymmetry, 0.3);
  EXPECT_EQ(c.robust.two_camera.tolerance_px, 2);
  EXPECT_FALSE(c.robust.write_rejected);
  for (const char* bad : {"robust: { quality: { max_asymetry: 0.3 } }\n",
                          "robust: { two_camera: { tolerance_px: 0 } }\n",
                          "robust: maybe\n"})
    EXPECT_THAT(ErrorOf(Good() + bad), HasSubstr("scene.yaml:8")) << bad;
}

TEST(SceneConfigTest, ErrorsNameFileLineKeyAndValue) {
  EXPECT_THAT(ErrorOf(Good() + "colour: red\n"),
              AllOf(HasSubstr("scene.yaml:8"), HasSubstr("unknown key 'colour'")));
  EXPECT_THAT(ErrorOf(Good() + "  speed: -3\n"),
              AllOf(HasSubstr("scene.yaml:8"), HasSubstr("scan.speed"), HasSubstr("-3")));
  std::string far = Good();
  far.replace(far.find("150"), 3, "300");
  EXPECT_THAT(ErrorOf(far),
              AllOf(HasSubstr("scan.standoff"), HasSubstr("300"), HasSubstr("[71, 242]")));
  std::string no_probe = Good();
  no_probe.replace(no_probe.find("probe: "), 7, "probe: missing/");
  EXPECT_THAT(ErrorOf(no_probe), AllOf(HasSubstr("key 'probe'"), HasSubstr("no such file")));
  EXPECT_THAT(ErrorOf("scan: { region: { min: [0,0], max: [1,1] }, standoff: 100 }\n"),
              HasSubstr("missing required key 'workpiece'"));
  EXPECT_THAT(ErrorOf(Good() + "extractor: { method: magic }\n"),
              HasSubstr("unknown extractor 'magic'"));
  EXPECT_THAT(ErrorOf(Good() + "render: { supersample: 0 }\n"), HasSubstr("render.supersample"));
}

}  // namespace
}  // namespace povscan::pipeline
