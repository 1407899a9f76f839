// The synchronisation chain inside a scan, and the sync study, over real loopback sockets.

#include "pipeline/sync_study.h"

#include <fstream>

#include "pipeline/scan_job.h"
#include "pipeline/sync_run.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kData = test::SourceDir() / "tests/pipeline/data";

TEST(SyncRunTest, EveryFrameGetsALatchedPose) {
  const SceneConfig c = LoadSceneConfig(kData / "small_sync.yaml");
  const RayCaster truth(c.workpiece);
  const robot::ScanPlan plan = PlanFor(c, truth);
  const auto dir = test::TempDir("run");
  const LatchRun run = RunLatching(plan, c.controller, dir / "latched.csv");
  EXPECT_EQ(run.controller.triggers, plan.frames.size());
  EXPECT_EQ(run.controller.latched, plan.frames.size());
  EXPECT_EQ(run.session.stats.packets, plan.frames.size());
  EXPECT_TRUE(run.session.stats.fin);
  const auto poses = FramePoses(plan, run, c.interpolation);
  int flagged = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const bool pass_end = i == 0 || i + 1 == poses.size() ||
                          plan.frames[i].pass != plan.frames[i - 1].pass ||
                          plan.frames[i].pass != plan.frames[i + 1].pass;
    if (!poses[i].ok) {
      // Flagged, not invented: only at a pass's ends can the bracketing latches be a whole
      // transition apart (the timer rounds a stamp down past its frame time), or missing.
      EXPECT_TRUE(pass_end) << "frame " << i << ": " << poses[i].flag;
      ++flagged;
      continue;
    }
    // Interrupt latching, 1 ms timer, 50 mm/s: within 0.05 mm of the truth.
    EXPECT_LT((poses[i].X.translation() - plan.frames[i].X_WP.translation()).norm(), 0.05 + 1e-9);
  }
  EXPECT_LE(flagged, 4);
}

TEST(SyncRunTest, ScanWithLatchedPoses) {
  const auto dir = test::TempDir("scan");
  ScanOptions opt;
  opt.progress = false;
  opt.max_frames = 6;
  RenderScan(LoadSceneConfig(kData / "small_sync.yaml"), dir, opt);
  const ReconstructSummary planned = ReconstructScan(dir, opt);
  opt.sync_tcp = true;
  RenderScan(LoadSceneConfig(kData / "small_sync.yaml"), dir, opt);
  const ReconstructSummary latched = ReconstructScan(dir, opt);
  EXPECT_EQ(planned.poses, PoseSource::kPlanned);
  EXPECT_EQ(latched.poses, PoseSource::kLatched);
  EXPECT_GT(latched.points, planned.points / 2);
  EXPECT_LT(latched.errors.rms_mm, 0.1);
  EXPECT_EQ(latched.errors.outliers, 0u);
  std::ifstream in(dir / "report.json");
  const std::string r((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(r.find("\"poses\": \"latched\""), std::string::npos);
  EXPECT_NE(r.find("\"mode\": \"interrupt\""), std::string::npos);
}

TEST(SyncStudyTest, ReactPollingCostsSpeedTimesCycleUnlessInterpolated) {
  const auto dir = test::TempDir("study");
  SyncStudyOptions opt;
  opt.speeds_mm_s = {100};
  opt.modes = {sync::LatchMode::kInterrupt, sync::LatchMode::kReact};
  opt.progress = false;
  const auto rows = RunSyncStudy(LoadSceneConfig(kData / "small_sync.yaml"), dir, opt);
  ASSERT_EQ(rows.size(), 6u);
  const auto& interrupt_raw = rows[0];
  const auto& react_raw = rows[3];
  const auto& react_interp = rows[4];
  EXPECT_EQ(react_raw.mode, "react");
  EXPECT_FALSE(react_raw.interpolate);
  // The paper: about speed x delay, 1.6 mm at 100 mm/s with 16 ms polling.
  EXPECT_LE(react_raw.max_mm, 1.6 + 1e-6);
  EXPECT_GT(react_raw.max_mm, 1.0);
  EXPECT_LT(react_interp.rms_mm, 0.1);
  // 1 ms at 100 mm/s; frames at the very end of a pass see the arm start to turn, hence p95.
  EXPECT_LT(interrupt_raw.p95_mm, 0.1 + 1e-6);
  for (const char* f : {"sync_study.csv", "sync_study.md", "sync_study.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
}

}  // namespace
}  // namespace povscan::pipeline
