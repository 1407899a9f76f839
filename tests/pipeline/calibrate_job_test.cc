// povscan calibrate end to end on a small set of real renders, and its refusals.

#include "pipeline/calibrate_job.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

std::filesystem::path WriteConfig(const std::string& name, const std::string& body) {
  const auto dir = test::TempDir("calibrate_" + name);
  const auto file = dir / "calibrate.yaml";
  std::ofstream(file) << "scene: " << (test::SourceDir() / "examples/step_block.yaml").string()
                      << "\n"
                      << body;
  return file;
}

const char* kTarget =
    "targets: [ { pattern: chessboard, cols: 11, rows: 8, pitch_mm: 4, pose: { xyz: [-20, -14, 0] "
    "} } ]\n";

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CalibrateJobTest, CalibratesFromRendersAndScoresAgainstTheTruth) {
  // 8 views, point-sampled (supersample 1): the figures docs/calibration.md gives for this set.
  const auto file = WriteConfig(
      "run",
      std::string(kTarget) + "views: { depths_mm: [-20, 20], tilts_deg: [0, 20], azimuths: 3 }\n");
  const CalibrateConfig c = LoadCalibrateConfig(file);
  CalibrateOptions opt;
  opt.progress = false;
  const auto dir = file.parent_path() / "out";
  const CalibrateSummary s = RunCalibration(c, dir, opt);
  EXPECT_GE(s.views, 4);  // of 8 planned: at 20 deg some views lose a corner of the board
  for (const std::string cam : {"cam0", "cam1"}) {
    EXPECT_LT(s.Score(cam + ".reprojection_rms").error, 0.1) << cam;
    EXPECT_LT(s.Score(cam + ".fx").error_pct, 0.3) << cam;
    EXPECT_LT(s.Score(cam + ".cx").error, 3) << cam;
    EXPECT_LT(s.Score(cam + ".k1").error, 0.05) << cam;
  }
  EXPECT_LT(s.Score("laser_plane.normal").error, 0.1);
  EXPECT_LT(s.Score("laser_plane.offset_at_150mm").error, 100);  // um
  EXPECT_LT(s.Score("laser_plane.flange.normal").error, 0.1);
  EXPECT_LT(s.Score("laser_plane.flange.offset_at_150mm").error, 100);  // um
  // Camera 0's pose in P is built from the plane, so their errors are one turn.
  EXPECT_NEAR(s.Score("laser_plane.normal").error, s.Score("cam0.X_PC.rotation").error, 1e-9);
  EXPECT_LT(s.Score("hand_eye." + s.hand_eye_best[0] + ".rotation").error, 0.2);
  EXPECT_LT(s.Score("hand_eye.refined.rotation").error, 0.2);
  EXPECT_LT(s.Score("hand_eye.refined.translation").error, 0.5);
  // The corners' distance from the truth's projections: what bounds the estimates.
  EXPECT_GT(s.Score("cam0.zhang.corner_error_rms").error, 0);
  EXPECT_LT(s.Score("cam0.zhang.corner_error_rms").error, 0.2);
  EXPECT_LT(s.Score("tool.X_FP.translation").error, 0.5);
  // The file reads back as the scene probe's calibration; another probe is refused.
  const Probe p = CalibratedProbe(c.scene, dir / "calibration.yaml");
  EXPECT_NEAR(p.cameras[0].fx, s.calibration.cameras[0].K(0, 0), 1e-9);
  SceneConfig other = c.scene;
  other.probe.id = "SN-0001";
  EXPECT_NE(ErrorOf([&] { CalibratedProbe(other, dir / "calibration.yaml"); }).find("is for probe"),
            std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir / "calibration.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "calibration.md"));
}

TEST(CalibrateJobTest, BothMethodsSideBySideTheSheetOfLightFromTheChessboard) {
  // method: both on small view and scan sets: the chessboard's estimate starts the sheet-of-light
  // method, whose figures and file join the chessboard's.
  const auto file =
      WriteConfig("both",
                  std::string(kTarget) +
                      "views: { depths_mm: [-20, 20], tilts_deg: [0, 20], azimuths: 3 }\n"
                      "method: both\n"
                      "sheet_of_light: { profile_step_mm: 2, column_step: 4, start: chessboard,\n"
                      "                  target: { pose: { xyz: [20, 0, 0] } } }\n");
  const CalibrateConfig c = LoadCalibrateConfig(file);
  CalibrateOptions opt;
  opt.progress = false;
  const auto dir = file.parent_path() / "out";
  const CalibrateSummary s = RunCalibration(c, dir, opt);
  ASSERT_TRUE(s.sheet_of_light);
  // It starts where the chessboard ended...
  EXPECT_NEAR(s.Score("sheet_of_light.start.laser_plane.normal").error,
              s.Score("laser_plane.normal").error,
              1e-9);
  // ...and fits the target's surface to micrometres with the chessboard's intrinsics held.
  EXPECT_LT(s.Score("sheet_of_light.rms").error, 20);  // um
  EXPECT_LT(s.Score("sheet_of_light.laser_plane.normal").error, 0.1);
  EXPECT_LT(s.Score("sheet_of_light.tool.X_FP.translation").error, 0.5);
  EXPECT_EQ(s.Score("sheet_of_light.cam0.fx").estimate, s.Score("cam0.fx").estimate);
  const Probe p = CalibratedProbe(c.scene, dir / "calibration_sheet_of_light.yaml");
  EXPECT_NEAR(p.cameras[0].fx, s.calibration.cameras[0].K(0, 0), 1e-9);
  EXPECT_TRUE(std::filesystem::exists(dir / "calibration.yaml"));
}

TEST(CalibrateJobTest, ShardsRenderDisjointImagesThatMakeTheWhole) {
  const auto file = WriteConfig(
      "shards",
      std::string(kTarget) + "views: { depths_mm: [0], tilts_deg: [0, 20], azimuths: 1 }\n");
  const CalibrateConfig c = LoadCalibrateConfig(file);
  const int n = CalibrationRenders(c);
  ASSERT_EQ(n, 2 * 2 * 2);  // 2 views x 2 cameras x (flood + laser on the first target)
  const auto dir = file.parent_path() / "out";
  CalibrateOptions opt;
  opt.progress = false;
  int rendered = 0;
  for (int k = 0; k < 3; ++k) {
    opt.shard = scene_gen::ShardSpec{k, 3};
    const CalibrateSummary s = RunCalibration(c, dir, opt);
    EXPECT_EQ(s.images, (n - k + 2) / 3) << "shard " << k;
    EXPECT_TRUE(s.scores.empty());  // nothing estimated
    rendered += s.images;
  }
  EXPECT_EQ(rendered, n);
  int files = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir / "images"))
    files += f.path().extension() == ".png";
  EXPECT_EQ(files, n);  // disjoint shards, every image once
  opt.shard = scene_gen::ShardSpec{8, 9};
  EXPECT_NE(ErrorOf([&] { RunCalibration(c, dir, opt); }).find("--shard: shard 8/9 has no image"),
            std::string::npos);
}

TEST(CalibrateJobTest, BadInputIsRefused) {
  CalibrateOptions opt;
  opt.progress = false;
  // No target.
  EXPECT_NE(ErrorOf([&] {
              LoadCalibrateConfig(WriteConfig("none", "views: {}\n"));
            }).find("missing required key 'targets'"),
            std::string::npos);
  // A target the arm cannot reach: 900 mm from the robot's base.
  const auto far = WriteConfig(
      "far",
      "targets: [ { pattern: chessboard, cols: 11, rows: 8, pose: { xyz: [500, 0, 0] } } ]\n");
  EXPECT_NE(ErrorOf([&] {
              RunCalibration(LoadCalibrateConfig(far), far.parent_path() / "out", opt);
            }).find("the robot cannot take"),
            std::string::npos);
  // Too few views: one view cannot calibrate a camera (refused after its four renders).
  const auto one =
      WriteConfig("one", std::string(kTarget) + "views: { depths_mm: [0], tilts_deg: [0] }\n");
  EXPECT_NE(ErrorOf([&] {
              RunCalibration(LoadCalibrateConfig(one), one.parent_path() / "out", opt);
            }).find("too few views"),
            std::string::npos);
  // A chessboard whose half turn maps it onto itself.
  EXPECT_THROW(LoadCalibrateConfig(WriteConfig(
                   "even", "targets: [ { pattern: chessboard, cols: 10, rows: 8 } ]\n")),
               Error);
}

}  // namespace
}  // namespace povscan::pipeline
