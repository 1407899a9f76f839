// The light band (scene_gen/light_band.h) bounds the light: on every example scene, full-frame
// renders are black outside each image's band, so rendering only the band gives the same images.
// With a highlight (brushed_step_block.yaml) the band is that of the workpiece's PeakResponse.
// Frames spread over each scan (its first and last, and the frame where the band is tallest) are
// checked here; POVSCAN_BAND_EVERY=1 checks every frame (docs/rendering.md gives that run).

#include "scene_gen/light_band.h"

#include <gmock/gmock.h>

#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/ray_caster.h"
#include "pipeline/scan_job.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

class LightBandTest : public ::testing::TestWithParam<const char*> {};

TEST_P(LightBandTest, FullRendersAreBlackOutsideTheBand) {
  const SceneConfig c = LoadSceneConfig(test::SourceDir() / "examples" / GetParam());
  const RayCaster truth(c.workpiece);
  const robot::ScanPlan plan = PlanFor(c, truth);
  const int n = static_cast<int>(plan.frames.size());
  const char* every_env = std::getenv("POVSCAN_BAND_EVERY");
  const int every = every_env ? std::max(1, std::atoi(every_env)) : std::max(1, n / 5);
  std::vector<int> frames;
  int tallest = 0, tallest_rows = -1;
  for (int f = 0; f < n; ++f) {
    const auto b =
        scene_gen::LitRowBand(c.probe, 0, plan.frames[f].X_TP, truth, c.workpiece.PeakResponse());
    if (b && (*b)[1] - (*b)[0] > tallest_rows) tallest_rows = (*b)[1] - (*b)[0], tallest = f;
    if (f % every == 0 || f == n - 1) frames.push_back(f);
  }
  frames.push_back(tallest);

  const fs::path dir = test::TempDir("band");
  fs::create_directories(dir / "scenes");
  const std::string inc = scene_gen::WorkpieceInclude(c.workpiece);
  std::ofstream(dir / "scenes/workpiece.inc") << inc;
  std::vector<scene_gen::RenderJob> jobs;
  std::vector<std::optional<std::array<int, 2>>> bands;
  for (int f : frames)
    for (int cam = 0; cam < static_cast<int>(c.probe.cameras.size()); ++cam) {
      scene_gen::RenderJob j;
      const std::string name = Str("f", f, "_cam", cam);
      j.scene_file = dir / "scenes" / (name + ".pov");
      j.scene_text =
          scene_gen::FrameScene(c.probe, cam, plan.frames[f].X_TP, c.workpiece, "workpiece.inc");
      j.image_file = dir / "images" / (name + ".png");
      j.width = c.probe.cameras[cam].width;
      j.height = c.probe.cameras[cam].height;
      j.dependency_key = scene_gen::HashText(inc);
      jobs.push_back(j);
      bands.push_back(scene_gen::LitRowBand(
          c.probe, cam, plan.frames[f].X_TP, truth, c.workpiece.PeakResponse()));
    }
  scene_gen::RenderAll(jobs, c.render);
  int lit_images = 0;
  for (size_t i = 0; i < jobs.size(); ++i) {
    const cv::Mat img = cv::imread(jobs[i].image_file.string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(img.empty()) << jobs[i].image_file;
    const int first = bands[i] ? (*bands[i])[0] : img.rows, last = bands[i] ? (*bands[i])[1] : -1;
    for (int r = 0; r < img.rows; ++r) {
      if (r >= first && r <= last) continue;
      ASSERT_EQ(cv::countNonZero(img.row(r)), 0)
          << jobs[i].image_file << ": row " << r << " lit outside the band " << first << "-"
          << last;
    }
    if (bands[i]) lit_images += cv::countNonZero(img.rowRange(first, last + 1)) > 0;
  }
  EXPECT_GT(lit_images, 0);  // the check saw light
  // The band is a real saving: the tallest is well inside the sensor.
  EXPECT_LT(tallest_rows, c.probe.cameras[0].height / 2);
}

INSTANTIATE_TEST_SUITE_P(Examples,
                         LightBandTest,
                         ::testing::Values("step_block.yaml",
                                           "pocket_mould.yaml",
                                           "multi_wall_mould.yaml",
                                           "teaching_overview.yaml",
                                           "sphere_on_plate.yaml",
                                           "step_block_noisy.yaml",
                                           "brushed_step_block.yaml"),
                         [](const auto& info) {
                           std::string s = info.param;
                           return s.substr(0, s.find('.'));
                         });

}  // namespace
}  // namespace povscan::pipeline
