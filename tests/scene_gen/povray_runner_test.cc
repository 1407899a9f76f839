#include "scene_gen/povray_runner.h"

#include <gmock/gmock.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "scene_gen/pov_writer.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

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

std::string ReadFileForTest(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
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

TEST(PovrayRunnerTest, AFailureAfterPovrayExitedLeavesNoTemporaries) {
  // The last frame of a batch is taken after povray has exited; a full disk or a failing callback
  // there must not leave the batch's private folder behind (it did: CI, faults_end_to_end).
  const auto dir = test::TempDir("r");
  const std::vector<RenderJob> jobs = {Job(dir, "a", 0.3)};
  EXPECT_THROW(RenderAll(jobs, RenderParams{}, {}, [](size_t, bool) { throw Error("cb", "no"); }),
               Error);
  EXPECT_EQ(LeftoverTemporaries(dir), 0);
}

TEST(PovrayRunnerTest, ARenderRemovesTemporariesOfDeadProcessesOnly) {
  // povscan killed by SIGKILL cannot clean up; the next render into the folder does. A temporary
  // of a live process (pid 1 stands in for one) is left alone.
  const auto dir = test::TempDir("r");
  fs::create_directories(dir / "images/.tmp-batch-999999999-3");
  fs::create_directories(dir / "scenes");
  std::ofstream(dir / "images/.tmp-batch-999999999-3/f.png") << "x";
  std::ofstream(dir / "images/.tmp-a.png.key-999999998") << "x";
  std::ofstream(dir / "scenes/.tmp-a.pov-999999997") << "x";
  fs::create_directories(dir / "images/.tmp-batch-1-0");
  RenderAll({Job(dir, "a", 0.3)}, RenderParams{});
  EXPECT_FALSE(fs::exists(dir / "images/.tmp-batch-999999999-3"));
  EXPECT_FALSE(fs::exists(dir / "images/.tmp-a.png.key-999999998"));
  EXPECT_FALSE(fs::exists(dir / "scenes/.tmp-a.pov-999999997"));
  EXPECT_TRUE(fs::exists(dir / "images/.tmp-batch-1-0"));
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

// The way povscan rendered before batching: one povray process per image, the scene as the input
// file, the same settings.
void RenderAlone(const RenderJob& j, const fs::path& out) {
  const std::string cmd = Str("povray +I",
                              j.scene_file,
                              " +O",
                              out,
                              " +W",
                              j.width,
                              " +H",
                              j.height,
                              " +FN16 Grayscale_Output=on File_Gamma=1.0 -D -V -P +SR",
                              j.first_row + 1,
                              " +ER",
                              j.last_row + 1,
                              " +L",
                              TemplateDir(),
                              " +L",
                              j.scene_file.parent_path(),
                              " +WT1 -A >/dev/null 2>&1");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST(PovrayRunnerTest, BatchedFramesMatchOneProcessPerImage) {
  // Frames of the step block seen by both cameras of the paper probe along a pass across the wall,
  // rendered as animations of several frames per povray process, are pixel for pixel the images
  // of one process per image.
  const Probe probe = test::PaperProbe();
  Workpiece w;
  w.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  w.parts.push_back(BoxSolid{{-20, -40, 10}, {60, 40, 50}});
  const auto dir = test::TempDir("batch");
  fs::create_directories(dir / "scenes");
  std::ofstream(dir / "scenes/workpiece.inc") << WorkpieceInclude(w);
  std::vector<RenderJob> jobs;
  for (int f = 0; f < 5; ++f)
    for (int cam = 0; cam < 2; ++cam) {
      RigidTransform X_WP = RigidTransform::Identity();
      X_WP.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
      X_WP.translation() = Eigen::Vector3d(-28 + 4 * f, 0, 200);
      RenderJob j;
      const std::string name = Str("f", f, "_cam", cam);
      j.scene_file = dir / "scenes" / (name + ".pov");
      j.scene_text = FrameScene(probe, cam, X_WP, 0.6, "workpiece.inc");
      j.image_file = dir / "images" / (name + ".png");
      j.width = 480;
      j.height = 640;
      j.first_row = 420 + 5 * cam;  // batches render the union of their jobs' rows
      j.last_row = 500 - 3 * f;
      jobs.push_back(j);
    }
  RenderParams p;
  p.processes = 2;
  p.frames_per_process = 4;
  const RenderStats stats = RenderAll(jobs, p);
  EXPECT_EQ(stats.rendered, 10);
  EXPECT_EQ(stats.processes, 3);
  EXPECT_GT(stats.povray_trace_s, 0);
  EXPECT_GT(stats.povray_trace_cpu_s, 0);
  EXPECT_LE(stats.povray_trace_cpu_s, stats.child_cpu_s);
  EXPECT_GE(stats.masked, 1);  // these rows cut the stripe: a batch lit rows beyond an image's own
  for (const RenderJob& j : jobs) {
    const fs::path alone = dir / ("alone_" + j.image_file.filename().string());
    RenderAlone(j, alone);
    const cv::Mat a = cv::imread(alone.string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread(j.image_file.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.type(), b.type());
    double peak = 0;
    cv::minMaxLoc(a, nullptr, &peak);
    EXPECT_GT(peak, 1000) << j.image_file;  // the stripe is in the image
    EXPECT_EQ(cv::countNonZero(a != b), 0) << j.image_file;
  }
  EXPECT_EQ(LeftoverTemporaries(dir / "images"), 0);
}

TEST(PovrayRunnerTest, ProvenanceNamesVersionTemplatesAndSettings) {
  const auto dir = test::TempDir("r");
  const RenderJob j = Job(dir, "a", 0.5);
  RenderAll({j}, RenderParams{});
  const std::string key = ReadFileForTest(j.image_file.string() + ".key");
  EXPECT_THAT(key, ::testing::StartsWith(CacheKey(j, RenderParams{}) + "\npovray: POV-Ray 3.7"));
  EXPECT_THAT(key, ::testing::HasSubstr("\ntemplates: " + TemplatesKey() + "\n"));
  EXPECT_THAT(key, ::testing::HasSubstr("\nsettings: +W16 +H12 +FN16"));
  EXPECT_EQ(key, Provenance(j, RenderParams{}));
  // The paths are not part of it: a moved folder keeps its cache.
  RenderJob moved = j;
  moved.scene_file = "/elsewhere/a.pov";
  EXPECT_EQ(CacheKey(moved, RenderParams{}), CacheKey(j, RenderParams{}));
}

TEST(PovrayRunnerTest, OnImageNamesEveryJobOnce) {
  const auto dir = test::TempDir("r");
  const std::vector<RenderJob> jobs = {Job(dir, "a", 0.2), Job(dir, "b", 0.4), Job(dir, "c", 0.6)};
  RenderAll({jobs[1]}, RenderParams{});  // b is reused below
  std::vector<int> seen(3, 0);
  RenderAll(jobs, RenderParams{}, {}, [&](size_t i, bool reused) {
    ++seen.at(i);
    EXPECT_EQ(reused, i == 1);
    EXPECT_TRUE(fs::exists(jobs[i].image_file));
  });
  EXPECT_THAT(seen, ::testing::ElementsAre(1, 1, 1));
}

TEST(PovrayRunnerTest, HashIsStableAndSensitive) {
  EXPECT_EQ(HashText("abc"), HashText("abc"));
  EXPECT_NE(HashText("abc"), HashText("abd"));
  EXPECT_EQ(HashText("").size(), 32u);
}

}  // namespace
}  // namespace povscan::scene_gen
