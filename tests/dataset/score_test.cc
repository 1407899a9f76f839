// povscan score's inputs and figures on a truth built by hand: the profiles file (every refusal
// with its file:line), validate's metrics per truth flag, unreported columns as dropouts, PLY
// clouds of any layout and their point-to-truth errors and coverage.

#include "dataset/score.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "cloud/ply_io.h"
#include "cloud/triangulation.h"
#include "tests/test_utilities/error_of.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::dataset {
namespace {

namespace fs = std::filesystem;
using cloud::TruthCrossing;
using cloud::TruthFlag;
using test::ErrorOf;

class ScoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("povscan_score_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    truth_.probe = test::PaperProbe();
    truth_.manifest.near_mm = truth_.probe.near_mm;
    truth_.manifest.far_mm = truth_.probe.far_mm;
    for (int cam = 0; cam < 2; ++cam) {
      ImageEntry im;
      im.image = cam;
      im.camera = cam;
      im.width = truth_.probe.cameras[cam].width;
      im.height = truth_.probe.cameras[cam].height;
      truth_.images.push_back(im);
      // Columns 0-9 cross nothing, 10-19 cross in the laser's shadow, the rest are valid.
      std::vector<std::vector<TruthCrossing>> columns(im.width);
      for (int u = 10; u < im.width; ++u) {
        TruthCrossing c;
        c.v = TrueRow(u);
        c.flag = u < 20 ? TruthFlag::kLaserShadowed : TruthFlag::kValid;
        c.p_W = *cloud::TriangulatePixel(truth_.probe, cam, u, c.v);
        c.n_W = Eigen::Vector3d::UnitY();
        columns[u].push_back(c);
      }
      truth_.crossings.push_back(columns);
    }
  }
  void TearDown() override { fs::remove_all(dir_); }
  static double TrueRow(int u) { return 300 + 0.01 * u; }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::string Refusal(const std::string& rows) {
    const fs::path f = Write("bad.csv", "image,column,row,valid\n" + rows);
    return ErrorOf([&] { ReadProfileFile(f, truth_.images); });
  }
  fs::path dir_;
  DatasetTruth truth_;
};

TEST_F(ScoreTest, ValidateMetricsPerFlagAndUnreportedColumnsAreDropouts) {
  // Detections 0.1 px low... high in columns 20-399, false ones in 10-14; 400-479 unreported.
  std::string csv = "row,image,column,confidence\n";
  for (int i = 0; i < 2; ++i) {
    for (int u = 10; u < 15; ++u) csv += Str(TrueRow(u), ',', i, ',', u, ",0.5\n");
    for (int u = 20; u < 400; ++u) csv += Str(TrueRow(u) + 0.1, ',', i, ',', u, ",0.9\n");
  }
  const auto profiles = ReadProfileFile(Write("p.csv", csv), truth_.images);
  ASSERT_EQ(profiles.size(), 2u);
  EXPECT_FALSE(profiles[0][450].valid);
  const ProfileScore s = ScoreProfiles(profiles, truth_);
  EXPECT_EQ(s.columns, 960u);
  EXPECT_EQ(s.all.truth_valid, 920u);
  EXPECT_EQ(s.all.detected, 770u);
  EXPECT_EQ(s.all.false_detections, 10u);
  EXPECT_EQ(s.all.missed, 160u);
  EXPECT_NEAR(s.all.BiasPx(), 0.1, 1e-9);
  EXPECT_NEAR(s.all.RmsPx(), 0.1, 1e-9);
  EXPECT_NEAR(s.all.DropoutRate(), 160.0 / 920, 1e-12);
  EXPECT_NEAR(s.all.FalseRate(), 10.0 / 770, 1e-12);
  // The 3D error is the distance between the triangulations of the two rows.
  double sq = 0;
  for (int i = 0; i < 2; ++i)
    for (int u = 20; u < 400; ++u)
      sq += (*cloud::TriangulatePixel(truth_.probe, i, u, TrueRow(u) + 0.1) -
             *cloud::TriangulatePixel(truth_.probe, i, u, TrueRow(u)))
                .squaredNorm();
  EXPECT_NEAR(s.all.RmsMm(), std::sqrt(sq / 760), 1e-9);
  EXPECT_GT(s.all.RmsMm(), 0.005);
  // Per flag: the valid columns hold every match and dropout, the shadowed ones the false
  // detections, the empty ones nothing.
  EXPECT_EQ(s.columns_by_flag[0], 920u);
  EXPECT_EQ(s.columns_by_flag[3], 20u);
  EXPECT_EQ(s.columns_by_flag[5], 20u);
  EXPECT_EQ(s.by_flag[0].detected, 760u);
  EXPECT_EQ(s.by_flag[0].false_detections, 0u);
  EXPECT_EQ(s.by_flag[0].missed, 160u);
  EXPECT_EQ(s.by_flag[3].detected, 10u);
  EXPECT_EQ(s.by_flag[3].false_detections, 10u);
  EXPECT_EQ(s.by_flag[5].detected, 0u);
  // scan's comparison of the same profiles.
  EXPECT_EQ(s.comparison.matched, 760u);
  EXPECT_EQ(s.comparison.false_detections, 10u);
  EXPECT_NEAR(s.comparison.RmsPx(), 0.1, 1e-9);
}

TEST_F(ScoreTest, DetectionsAtAnExpectedGhostAreNamedAndAnOldDatasetSaysItCannotTell) {
  // Image 0 expects ghosts at the detection in columns 10-14 (shadowed: false detections), at
  // row 500 in columns 30-39, and at row 250 in column 40; image 1 none.
  truth_.ghosts.assign(2, {});
  for (int i = 0; i < 2; ++i) truth_.ghosts[i].resize(truth_.images[i].width);
  cloud::GhostCrossing g;
  for (int u = 10; u < 15; ++u) truth_.ghosts[0][u] = {g};
  for (int u = 10; u < 15; ++u) truth_.ghosts[0][u][0].v = TrueRow(u);
  g.v = 500;
  for (int u = 30; u < 40; ++u) truth_.ghosts[0][u] = {g};
  g.v = 250;
  truth_.ghosts[0][40] = {g};
  std::string csv = "image,column,row\n";
  for (int i = 0; i < 2; ++i) {
    for (int u = 10; u < 15; ++u) csv += Str(i, ',', u, ',', TrueRow(u), '\n');
    for (int u = 30; u < 35; ++u) csv += Str(i, ',', u, ",500.25\n");  // wrong: on the ghost
    for (int u = 35; u < 41; ++u) csv += Str(i, ',', u, ',', TrueRow(u), '\n');  // right
  }
  const auto profiles = ReadProfileFile(Write("p.csv", csv), truth_.images);
  const ProfileScore s = ScoreProfiles(profiles, truth_);
  EXPECT_TRUE(s.ghosts_known);
  EXPECT_EQ(s.comparison.ghost_columns, 16u);
  // Image 0's false detections in 10-14 and wrong ones in 30-34; image 1's are not at a ghost.
  EXPECT_EQ(s.comparison.ghost_detections, 10u);
  EXPECT_EQ(s.comparison.false_detections, 10u);
  EXPECT_EQ(s.comparison.wrong, 10u);
  WriteProfileScore(s, dir_ / "p.csv", dir_ / "out");
  std::ifstream js(dir_ / "out" / "score.json");
  const std::string j((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(j.find("\"ghost_detections\": 10"), std::string::npos) << j;
  EXPECT_NE(j.find("\"ghost_columns\": 16"), std::string::npos) << j;
  // A schema-1 dataset has no ghosts.csv: the score says the ghosts are not known (null).
  truth_.manifest.schema_version = 1;
  truth_.ghosts.clear();
  const ProfileScore old = ScoreProfiles(profiles, truth_);
  EXPECT_FALSE(old.ghosts_known);
  EXPECT_EQ(old.comparison.ghost_detections, 0u);
  WriteProfileScore(old, dir_ / "p.csv", dir_ / "out");
  std::ifstream js1(dir_ / "out" / "score.json");
  const std::string j1((std::istreambuf_iterator<char>(js1)), std::istreambuf_iterator<char>());
  EXPECT_NE(j1.find("\"ghost_detections\": null"), std::string::npos) << j1;
  std::ifstream md(dir_ / "out" / "score.md");
  const std::string m((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(m.find("Ghosts: not known"), std::string::npos);
}

TEST_F(ScoreTest, ProfileFileRoundTripsExactly) {
  std::vector<image_proc::StripeProfile> p(2);
  for (int i = 0; i < 2; ++i) {
    p[i].resize(truth_.images[i].width);
    for (size_t u = 0; u < p[i].size(); u += 3) p[i][u] = {TrueRow(u) + 1.0 / 3, true, 0.7, 0.7};
  }
  WriteProfileFile(p, dir_ / "p.csv");
  const auto q = ReadProfileFile(dir_ / "p.csv", truth_.images);
  for (int i = 0; i < 2; ++i)
    for (size_t u = 0; u < p[i].size(); ++u) {
      ASSERT_EQ(q[i][u].valid, p[i][u].valid);
      if (p[i][u].valid) {
        EXPECT_EQ(q[i][u].v, p[i][u].v);
      }
    }
}

TEST_F(ScoreTest, EveryBadRowIsRefusedWithItsLine) {
  EXPECT_NE(Refusal("0,1,300,1\n0,2,300\n").find("bad.csv:3: malformed row"), std::string::npos);
  EXPECT_NE(Refusal("0,1,300,1\n7,2,300,1\n").find("bad.csv:3: unknown image 7"),
            std::string::npos);
  EXPECT_NE(Refusal("x,2,300,1\n").find("bad.csv:2: image 'x'"), std::string::npos);
  EXPECT_NE(Refusal("1,480,300,1\n").find("bad.csv:2: column 480 out of range 0..479"),
            std::string::npos);
  EXPECT_NE(Refusal("1,-1,300,1\n").find("bad.csv:2: column -1"), std::string::npos);
  EXPECT_NE(Refusal("0,3,nan,1\n").find("bad.csv:2: row 'nan' is not a finite number"),
            std::string::npos);
  EXPECT_NE(Refusal("0,3,inf,1\n").find("bad.csv:2: row 'inf'"), std::string::npos);
  EXPECT_NE(Refusal("0,3,700,1\n").find("bad.csv:2: row 700 is outside image 0"),
            std::string::npos);
  EXPECT_NE(Refusal("0,3,300,2\n").find("bad.csv:2: valid '2'"), std::string::npos);
  EXPECT_NE(Refusal("0,3,300,1\n0,3,301,1\n")
                .find("bad.csv:3: image 0 column 3 reported twice "
                      "(first at line 2)"),
            std::string::npos);
  // A row without a stripe may leave its row empty or nan.
  const fs::path ok = Write("ok.csv", "image,column,row,valid\n0,3,nan,0\n0,4,,0\n");
  EXPECT_FALSE(ReadProfileFile(ok, truth_.images)[0][3].valid);
  const fs::path hdr = Write("h.csv", "image,column,depth\n");
  EXPECT_NE(ErrorOf([&] { ReadProfileFile(hdr, truth_.images); })
                .find("h.csv:1: unknown column "
                      "'depth'"),
            std::string::npos);
}

TEST_F(ScoreTest, CloudErrorIsTheDistanceToTheTrueSurface) {
  // Every other valid true point of image 0, moved 0.1 mm along its normal; one far away.
  std::vector<Eigen::Vector3d> points;
  for (int u = 20; u < 480; u += 2)
    points.push_back(truth_.crossings[0][u][0].p_W + 0.1 * Eigen::Vector3d::UnitY());
  points.push_back(Eigen::Vector3d(1e4, 0, 0));
  const CloudScore s = ScoreCloud(points, truth_);
  EXPECT_EQ(s.points, 231u);
  EXPECT_EQ(s.truth_points, 920u);
  EXPECT_EQ(s.errors.no_surface, 1u);
  EXPECT_EQ(s.errors.outliers, 1u);
  EXPECT_NEAR(s.errors.rms_mm, 0.1, 1e-9);
  EXPECT_NEAR(s.errors.max_mm, 0.1, 1e-9);
  // Image 0's and image 1's valid points lie on the same laser plane, so both are near the cloud
  // only where image 0's are: every point of image 0 (neighbours 0.1 mm apart are within 0.5 mm).
  EXPECT_GE(s.covered, 460u);
}

}  // namespace
}  // namespace povscan::dataset
