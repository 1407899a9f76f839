// The typed scan session: written and read back into the same struct; bad files refused with
// the file and the field; a changed input refused.

#include "pipeline/scan_session.h"

#include <gmock/gmock.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "pipeline/files.h"
#include "scene_gen/povray_runner.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

ScanSession Example(const fs::path& dir) {
  ScanSession s;
  s.status = "rendered";
  s.config = dir / "scene.yaml";
  WriteText(s.config, "scene\n");
  s.inputs = {{s.config, scene_gen::HashText("scene\n")}};
  s.settings = {{"max_frames", "4", "4", ""}, {"poses", "latched", "latched", "a note"}};
  s.used.extractor = image_proc::ExtractorMethod::kPlugin;
  s.used.extractor_plugin = "/opt/extractors/libmyfit.so";
  s.used.max_frames = 4;
  s.used.poses = PoseSource::kLatched;
  s.used.full_frame = true;
  s.used.ground_truth = false;
  s.used.coverage = false;
  s.used.overview_every = 3;
  s.window.depth_near_mm = 149.5;
  s.window.depth_far_mm = 201.25;
  s.window.rows = {{10, 140}, {12, 143}};
  s.window.max_rows = 132;
  s.window.max_frame_rate_hz = 143.7;
  s.frame_rate_hz = 100;
  s.passes = 2;
  s.path_length_mm = 204.01871345029239;
  s.scan_time_s = 3.7434580896686158;
  s.line_width_mm = 55.023391812865505;
  for (int f = 0; f < 2; ++f) {
    // Poses that a decimal printout with fewer than 17 digits would not round-trip.
    s.frames.push_back({f,
                        0.01 * f + 1e-17,
                        f,
                        90.0 * f,
                        {-7.000000000000001, 1.0 / 3, 200, 0.1, 179.99999999999997, -90},
                        {1, 2, 3, 4, 5, 6}});
    for (int c = 0; c < 2; ++c)
      s.images.push_back({f, c, "images/x.png", "scenes/x.pov", 10 + c, 140 + c});
  }
  s.render = {54.3, 4, 0, 16, 41.1, 0.047, 1};
  s.robot = ArmFigures{"viper_s650", "lefty-above-noflip", 31.8, 40.9};
  s.clearance.closest.distance_mm = 129.99999999999997;
  s.clearance.closest.body = "probe";
  s.clearance.closest.obstacle = "part 1 (box)";
  s.clearance.time_s = 1.5;
  s.clearance.frame = 7;
  s.clearance.margin_mm = 5;
  s.clearance.poses_checked = 355;
  s.arm_checked = true;
  SyncFigures y;
  y.mode = sync::LatchMode::kReact;
  y.interpolate = false;
  y.triggers = 2;
  y.latched = 2;
  y.packets = 2;
  y.fin = true;
  y.frames_flagged = 1;
  y.frames = {{true, "", {1, 2, 3, 4, 5, 6}}, {false, "gap", {}}};
  y.report = "2 packets";
  s.sync = y;
  s.notes = {"a note"};
  return s;
}

TEST(ScanSessionTest, ReadsBackWhatItWrote) {
  const auto dir = test::TempDir("session");
  const ScanSession s = Example(dir);
  WriteSession(s, dir);
  const ScanSession r = ReadSession(dir);
  EXPECT_EQ(r.status, s.status);
  EXPECT_EQ(r.config, s.config);
  EXPECT_EQ(r.inputs, s.inputs);
  ASSERT_EQ(r.settings.size(), 2u);
  EXPECT_EQ(r.settings[1].note, "a note");
  EXPECT_EQ(r.used.extractor, s.used.extractor);
  EXPECT_EQ(r.used.extractor_plugin, "/opt/extractors/libmyfit.so");
  EXPECT_EQ(r.used.max_frames, 4);
  EXPECT_EQ(r.used.poses, PoseSource::kLatched);
  EXPECT_TRUE(r.used.full_frame);
  EXPECT_FALSE(r.used.ground_truth);
  EXPECT_EQ(r.used.overview_every, 3);
  EXPECT_EQ(r.window.rows, s.window.rows);
  EXPECT_EQ(r.window.depth_far_mm, s.window.depth_far_mm);
  EXPECT_EQ(r.path_length_mm, s.path_length_mm);  // exactly: doubles round-trip
  ASSERT_EQ(r.frames.size(), 2u);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(r.frames[f].time_s, s.frames[f].time_s);
    EXPECT_EQ(r.frames[f].location_T.x, s.frames[f].location_T.x);
    EXPECT_EQ(r.frames[f].location_T.y, s.frames[f].location_T.y);
    EXPECT_EQ(r.frames[f].location_T.pitch, s.frames[f].location_T.pitch);
    EXPECT_TRUE(test::CompareMatrices(
        r.frames[f].X_TP().matrix(), s.frames[f].X_TP().matrix(), 0));  // bit-identical pose
  }
  ASSERT_EQ(r.images.size(), 4u);
  EXPECT_EQ(r.images[3].camera, 1);
  EXPECT_EQ(r.images[3].last_row, 141);
  EXPECT_EQ(r.render.cpu_s, 41.1);
  ASSERT_TRUE(r.robot);
  EXPECT_EQ(r.robot->branch, "lefty-above-noflip");
  EXPECT_EQ(r.clearance.closest.distance_mm, s.clearance.closest.distance_mm);
  EXPECT_EQ(r.clearance.poses_checked, 355);
  ASSERT_TRUE(r.sync);
  EXPECT_EQ(r.sync->mode, sync::LatchMode::kReact);
  EXPECT_FALSE(r.Usable(1));
  EXPECT_TRUE(r.Usable(0));
  EXPECT_EQ(r.sync->frames[1].flag, "gap");
  EXPECT_EQ(r.notes, s.notes);
  // Written twice, the same text: the session is a pure function of the struct.
  const std::string once = ReadText(SessionFile(dir));
  WriteSession(r, dir);
  EXPECT_EQ(ReadText(SessionFile(dir)), once);
}

std::string ErrorOf(const fs::path& dir) {
  try {
    ReadSession(dir);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScanSessionTest, BadFilesAreRefusedWithTheFileAndTheField) {
  const auto dir = test::TempDir("session");
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("no session.json here"));
  WriteSession(Example(dir), dir);
  auto edit = [&](const std::function<void(nlohmann::json&)>& change) {
    nlohmann::json j = nlohmann::json::parse(ReadText(SessionFile(dir)));
    change(j);
    WriteText(SessionFile(dir), j.dump());
  };
  edit([](auto& j) { j["schema_version"] = 99; });
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("schema_version 99"));
  WriteSession(Example(dir), dir);
  edit([](auto& j) { j.erase("frames"); });
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("frames"));
  WriteSession(Example(dir), dir);
  edit([](auto& j) { j["used"]["extractor"] = "sobel"; });
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("'sobel' is not one of peak | cog"));
  WriteSession(Example(dir), dir);
  edit([](auto& j) { j["frames"][0]["T"] = {1, 2, 3}; });
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("a V+ location is 6 numbers"));
  WriteSession(Example(dir), dir);
  edit([](auto& j) { j["images"].erase(0); });
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("3 images for 2 frames and 2 cameras"));
  WriteText(SessionFile(dir), "{ not json");
  EXPECT_THAT(ErrorOf(dir), testing::HasSubstr("session.json: not a valid session file"));
}

TEST(ScanSessionTest, AChangedInputIsRefused) {
  const auto dir = test::TempDir("session");
  const ScanSession s = Example(dir);
  EXPECT_NO_THROW(CheckInputsUnchanged(s));
  WriteText(s.config, "scene, edited\n");
  try {
    CheckInputsUnchanged(s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("scene.yaml: changed since the scan was planned"));
  }
  fs::remove(s.config);
  EXPECT_THROW(CheckInputsUnchanged(s), Error);
}

}  // namespace
}  // namespace povscan::pipeline
