#include "scene_gen/povray_runner.h"

#include <gmock/gmock.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::scene_gen {
namespace {

namespace fs = std::filesystem;

std::string Scene(double brightness) {
  return Str(
      "#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n",
      "camera { perspective location <0,0,0> direction <0,0,1> right <1,0,0> up <0,0.75,0> }\n",
      "box { <-10,-10,5>, <10,10,6> pigment { rgb ",
      brightness,
      " } finish { ambient 0 diffuse 0 emission 1 } }\n");
}

RenderJob Job(const fs::path& dir, const std::string& name, double brightness) {
  RenderJob j;
  j.scene_file = dir / "scenes" / (name + ".pov");
  j.scene_text = Scene(brightness);
  j.image_file = dir / "images" / (name + ".png");
  j.width = 16;
  j.height = 12;
  return j;
}

int LeftoverTemporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    n += e.path().filename().string().rfind(".tmp-", 0) == 0;
  return n;
}

TEST(PovrayRunnerTest, RendersSixteenBitGrayscale) {
  const auto dir = test::TempDir("r");
  RenderAll({Job(dir, "a", 0.5)}, RenderParams{});
  const cv::Mat img = cv::imread((dir / "images/a.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(img.type(), CV_16UC1);
  EXPECT_EQ(img.cols, 16);
  EXPECT_EQ(img.rows, 12);
  EXPECT_NEAR(img.at<uint16_t>(6, 8), 0.5 * 65535, 1.0);  // linear: no gamma
  EXPECT_EQ(LeftoverTemporaries(dir), 0);
}

TEST(PovrayRunnerTest, CacheReusesUnchangedScenesOnly) {
  const auto dir = test::TempDir("r");
  std::vector<RenderJob> jobs = {Job(dir, "a", 0.2), Job(dir, "b", 0.4), Job(dir, "c", 0.6)};
  const RenderStats first = RenderAll(jobs, RenderParams{});
  EXPECT_EQ(first.rendered, 3);
  EXPECT_EQ(first.reused, 0);
  const RenderStats again = RenderAll(jobs, RenderParams{});
  EXPECT_EQ(again.rendered, 0);
  EXPECT_EQ(again.reused, 3);
  // A changed scene, a deleted image and a changed render setting are rendered again.
  jobs[1].scene_text = Scene(0.9);
  fs::remove(dir / "images/c.png");
  const RenderStats third = RenderAll(jobs, RenderParams{});
  EXPECT_EQ(third.rendered, 2);
  EXPECT_EQ(third.reused, 1);
  const cv::Mat b = cv::imread((dir / "images/b.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_NEAR(b.at<uint16_t>(6, 8), 0.9 * 65535, 1.0);
  RenderParams ss;
  ss.supersample = 2;
  EXPECT_EQ(RenderAll(jobs, ss).rendered, 3);
}

TEST(PovrayRunnerTest, AnImageWithoutItsKeyIsNotTrusted) {
  // A render killed between writing the image and its key leaves no key: it must be redone.
  const auto dir = test::TempDir("r");
  const std::vector<RenderJob> jobs = {Job(dir, "a", 0.3)};
  RenderAll(jobs, RenderParams{});
  fs::remove(dir / "images/a.png.key");
  EXPECT_EQ(RenderAll(jobs, RenderParams{}).rendered, 1);
}

TEST(PovrayRunnerTest, WindowOfInterestLeavesOtherRowsBlack) {
  const auto dir = test::TempDir("r");
  RenderJob j = Job(dir, "w", 0.5);
  j.first_row = 4;
  j.last_row = 7;
  RenderAll({j}, RenderParams{});
  const cv::Mat img = cv::imread(j.image_file.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.at<uint16_t>(3, 8), 0);
  EXPECT_GT(img.at<uint16_t>(4, 8), 30000);
  EXPECT_GT(img.at<uint16_t>(7, 8), 30000);
  EXPECT_EQ(img.at<uint16_t>(8, 8), 0);
}

TEST(PovrayRunnerTest, FailureShowsPovraysMessageAndTheScene) {
  const auto dir = test::TempDir("r");
  RenderJob j = Job(dir, "bad", 0.5);
  j.scene_text = "#version 3.7;\nsphere { <0,0,5>, 1 pigment { rgb 1 } \n";  // unbalanced brace
  try {
    RenderAll({j, Job(dir, "good", 0.5)}, RenderParams{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("bad.pov"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("povray failed"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("Parse Error"));
  }
  EXPECT_FALSE(fs::exists(dir / "images/bad.png"));
  EXPECT_EQ(LeftoverTemporaries(dir / "images"), 0);
}

TEST(PovrayRunnerTest, MissingBinaryIsAClearError) {
  const auto dir = test::TempDir("r");
  RenderParams p;
  p.povray = "/nonexistent/povray";
  EXPECT_THROW(RenderAll({Job(dir, "a", 0.5)}, p), Error);
}

TEST(PovrayRunnerTest, HashIsStableAndSensitive) {
  EXPECT_EQ(HashText("abc"), HashText("abc"));
  EXPECT_NE(HashText("abc"), HashText("abd"));
  EXPECT_EQ(HashText("").size(), 32u);
}

}  // namespace
}  // namespace povscan::scene_gen
