// The teaching overview: its camera frames what it is told to, and a real render shows the
// laser sheet where the probe is and the part turned with the table.

#include "scene_gen/overview.h"

#include <gmock/gmock.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::scene_gen {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;

TEST(OverviewCameraTest, LooksAtItsTargetWithUpUp) {
  OverviewParams p;
  p.position = Vector3d(500, -600, 400);
  p.look_at = Vector3d(10, 20, 30);
  p.width = 200;
  p.height = 100;
  const CameraModel c = OverviewCamera(p, Eigen::AlignedBox3d(Vector3d::Zero(), Vector3d::Ones()));
  const Eigen::Vector2d centre = c.Project(*p.look_at);
  EXPECT_NEAR(centre.x(), 99.5, 1e-9);
  EXPECT_NEAR(centre.y(), 49.5, 1e-9);
  // A point above the target is higher in the picture (smaller v).
  EXPECT_LT(c.Project(*p.look_at + Vector3d(0, 0, 50)).y(), 49.5 - 1);
  EXPECT_NEAR(c.X_PC.linear().determinant(), 1, 1e-12);
  // The default view frames a box: all its corners are inside the picture.
  OverviewParams d;
  const Eigen::AlignedBox3d box(Vector3d(-500, -100, 0), Vector3d(100, 100, 700));
  const CameraModel dc = OverviewCamera(d, box);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector2d px =
        dc.Project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)));
    EXPECT_GT(px.x(), 0);
    EXPECT_LT(px.x(), d.width);
    EXPECT_GT(px.y(), 0);
    EXPECT_LT(px.y(), d.height);
  }
}

TEST(OverviewSceneTest, RenderShowsTheSheetAndTheTurnedPart) {
  const fs::path dir = test::TempDir("overview");
  Workpiece w;
  w.parts.push_back(BoxSolid{{0, -10, 0}, {60, 10, 20}});  // off-centre: turning moves it
  robot::RotaryTable table;
  table.radius_mm = 70;
  w.parts.push_back(table.Disc());
  std::ofstream(dir / "workpiece.inc") << WorkpieceInclude(w);
  Probe probe;
  probe.cameras.resize(1);
  probe.far_mm = 150;
  OverviewParams p;
  p.position = Vector3d(0, -400, 400);
  p.look_at = Vector3d(0, 0, 50);
  p.width = 160;
  p.height = 120;
  const CameraModel cam = OverviewCamera(p, {});
  OverviewState st;
  st.X_WP.translation() = Vector3d(30, 0, 150);
  st.X_WP.linear() = Vector3d(1, -1, -1).asDiagonal();  // looking down
  st.housing_P.half = {15, 30, 15};
  st.housing_P.X.translation() = Vector3d(0, 0, -20);
  std::vector<RenderJob> jobs;
  for (double deg : {0.0, 90.0}) {
    st.table_deg = deg;
    RenderJob j;
    j.scene_file = dir / Str("overview_", deg, ".pov");
    j.scene_text = OverviewScene(cam, probe, st, table, -0.5, "workpiece.inc");
    j.image_file = dir / Str("overview_", deg, ".png");
    j.width = p.width;
    j.height = p.height;
    j.display = true;
    jobs.push_back(j);
  }
  RenderAll(jobs, RenderParams{});
  const cv::Mat a = cv::imread(jobs[0].image_file.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(jobs[1].image_file.string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(a.cols, 160);
  ASSERT_EQ(a.rows, 120);
  // Half-way down the sheet, below the laser origin and above the part: red.
  const Eigen::Vector2d px = cam.Project(Vector3d(30, 0, 150 - 40));
  const cv::Vec3b bgr = a.at<cv::Vec3b>(static_cast<int>(px.y()), static_cast<int>(px.x()));
  EXPECT_GT(bgr[2], bgr[1] + 40) << "bgr " << bgr;
  EXPECT_GT(bgr[2], bgr[0] + 40) << "bgr " << bgr;
  // The block's front face (y = -10, facing the camera) near its far end at table 0; at 90
  // degrees the block has turned away and the same pixel sees the table top.
  const Eigen::Vector2d q = cam.Project(Vector3d(45, -10, 10));
  const cv::Vec3b at0 = a.at<cv::Vec3b>(static_cast<int>(q.y()), static_cast<int>(q.x()));
  const cv::Vec3b at90 = b.at<cv::Vec3b>(static_cast<int>(q.y()), static_cast<int>(q.x()));
  EXPECT_GT(cv::norm(cv::Vec3d(at0) - cv::Vec3d(at90)), 20) << at0 << " vs " << at90;
}

}  // namespace
}  // namespace povscan::scene_gen
