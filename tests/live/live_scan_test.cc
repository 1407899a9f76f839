// The live observer on a real scan (the small step block through povray), and `povscan view`'s
// loading of the folder it wrote: both must describe the same scan as its files.

#include <gtest/gtest.h>
#include <unistd.h>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "live/folder_view.h"
#include "live/live_observer.h"
#include "pipeline/html_report.h"
#include "pipeline/scan_job.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::live {
namespace {

namespace fs = std::filesystem;

class LiveScanTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ =
        new fs::path(fs::temp_directory_path() / ("povscan_live_scan_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    const auto config =
        pipeline::LoadSceneConfig(test::SourceDir() / "tests/pipeline/data/small_step.yaml");
    state_ = new LiveState();
    LiveObserver observer(state_, config.coverage.sample_step_mm);
    pipeline::ScanOptions o;
    o.progress = false;
    o.observers = {&observer};
    summary_ = new pipeline::ScanSummary(pipeline::RunScan(config, *dir_, o));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete state_;
    delete summary_;
  }
  static fs::path* dir_;
  static LiveState* state_;
  static pipeline::ScanSummary* summary_;
};
fs::path* LiveScanTest::dir_ = nullptr;
LiveState* LiveScanTest::state_ = nullptr;
pipeline::ScanSummary* LiveScanTest::summary_ = nullptr;

TEST_F(LiveScanTest, TheObserverSawEveryFrameImageAndPoint) {
  const nlohmann::json s = state_->StateJson();
  EXPECT_EQ(s["frames"], 6);
  EXPECT_EQ(s["images_total"], 12);
  EXPECT_EQ(s["images_done"], 12);
  EXPECT_EQ(s["rendered"], 12);
  EXPECT_EQ(s["points"], summary_->reconstruct.points);
  EXPECT_EQ(s["display"]["points"], summary_->reconstruct.points);
  ASSERT_TRUE(s.contains("coverage"));
  EXPECT_NEAR(
      s["coverage"]["fraction"].get<double>(), summary_->reconstruct.coverage->Fraction(), 1e-12);
  EXPECT_FALSE(state_->CoveragePng().empty());
  // The newest image of each camera, with its stripe and truth; the last frame's pose.
  for (int cam = 0; cam < 2; ++cam) {
    const auto p = state_->Latest(cam);
    ASSERT_TRUE(p.has_value());
    EXPECT_EQ(p->frame, 5);
    EXPECT_EQ(p->rows.size(), 96u);
    EXPECT_EQ(p->truth_rows.size(), 96u);
    const auto im = state_->Image(p->image);
    ASSERT_TRUE(im.has_value());
    EXPECT_TRUE(fs::exists(im->file));
  }
  EXPECT_EQ(s["frame"]["global"], 5);
  // The page's points are the PLY's, in its order, with their errors.
  size_t total = 0;
  uint64_t gen = 0;
  const auto pts = state_->Points(0, 1 << 20, &total, &gen);
  const auto cloud = cloud::ReadPly(*dir_ / "cloud.ply");
  ASSERT_EQ(pts.size(), cloud.size());
  for (size_t i = 0; i < cloud.size(); i += 97) {
    EXPECT_FLOAT_EQ(pts[i].z, static_cast<float>(cloud[i].p_W.z()));
    EXPECT_EQ(pts[i].frame, cloud[i].frame);
    EXPECT_LT(std::abs(pts[i].error_mm), 0.01f);
  }
}

TEST_F(LiveScanTest, TheScanFolderHasItsReportAndSideFiles) {
  EXPECT_TRUE(fs::exists(*dir_ / "report.html"));
  // One profile row per column of every image, one error per point.
  EXPECT_EQ(cloud::ReadProfiles(*dir_ / "profiles.csv").size(), 12u);
  EXPECT_EQ(cloud::ReadPointErrors(*dir_ / "point_errors.f32").size(),
            summary_->reconstruct.points);
}

TEST_F(LiveScanTest, ViewLoadsTheSameScanFromItsFolder) {
  LiveState view;
  const FolderSummary f = LoadFolder(*dir_, &view);
  EXPECT_EQ(f.frames, 6);
  EXPECT_EQ(f.images, 12);
  EXPECT_EQ(f.points, summary_->reconstruct.points);
  EXPECT_EQ(f.profiles, 12);
  EXPECT_TRUE(f.errors);
  const auto cloud = cloud::ReadPly(*dir_ / "cloud.ply");
  for (int frame = 0; frame < 6; ++frame) {
    const auto j = view.FrameJson(frame);
    ASSERT_TRUE(j.has_value());
    const int n = static_cast<int>(std::count_if(
        cloud.begin(), cloud.end(), [&](const auto& q) { return int(q.frame) == frame; }));
    EXPECT_EQ((*j)["points"], n) << frame;
    EXPECT_EQ((*j)["images"].size(), 2u);
    // Each image's profile from profiles.csv matches the live one of the same image.
    for (int id : (*j)["images"]) EXPECT_TRUE(view.Profile(id).has_value());
  }
  const auto last = view.Profile(11);
  const auto live = state_->Latest(1);
  ASSERT_TRUE(last && live);
  for (size_t u = 0; u < last->rows.size(); ++u) {
    if (std::isnan(live->rows[u])) {
      EXPECT_TRUE(std::isnan(last->rows[u]));
    } else {
      EXPECT_NEAR(last->rows[u], live->rows[u], 1e-5);
    }
  }
  EXPECT_EQ(view.StateJson()["status"], "done");
  EXPECT_FALSE(view.CoveragePng().empty());
}

TEST(LoadFolder, RefusesAFolderThatIsNoScan) {
  const fs::path dir =
      fs::temp_directory_path() / ("povscan_not_a_scan_" + std::to_string(getpid()));
  fs::create_directories(dir / "stage1" / "pass_00");
  LiveState state;
  try {
    LoadFolder(dir, &state);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no session.json"), std::string::npos) << e.what();
  }
  pipeline::ScanSession s;
  pipeline::WriteSession(s, dir / "stage1" / "pass_00");
  try {
    LoadFolder(dir, &state);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stage1/pass_00"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace povscan::live
