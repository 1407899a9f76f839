// A dataset's files round-trip exactly: the manifest (strict), images.csv, the truth per column
// and crossing, and the calibration file, whose probe triangulates as the true one does.

#include "dataset/truth_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>

#include "cloud/triangulation.h"
#include "tests/test_utilities/error_of.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::dataset {
namespace {

namespace fs = std::filesystem;
using cloud::TruthCrossing;
using cloud::TruthFlag;

class TruthFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("povscan_truth_files_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TruthFilesTest, ManifestRoundTripsAndRefusesUnknownKeys) {
  Manifest m;
  m.config = "/x/scene.yaml";
  m.extractor = "gaussian";
  m.frames = 3;
  m.images = 6;
  m.cameras = {"left", "right"};
  m.near_mm = 71;
  m.far_mm = 242.5;
  m.sensor_model = true;
  m.bit_depth = 10;
  m.sensor_seed = 42;
  WriteManifest(m, dir_ / "dataset.yaml");
  const Manifest r = ReadManifest(dir_ / "dataset.yaml");
  EXPECT_EQ(r.images, 6);
  EXPECT_EQ(r.cameras, m.cameras);
  EXPECT_EQ(r.far_mm, 242.5);
  EXPECT_EQ(r.bit_depth, 10);
  EXPECT_EQ(r.sensor_seed, 42u);
  std::ofstream(dir_ / "dataset.yaml", std::ios::app) << "colour: blue\n";
  EXPECT_NE(test::ErrorOf([&] { ReadManifest(dir_ / "dataset.yaml"); }).find("colour"),
            std::string::npos);
}

TEST_F(TruthFilesTest, TruthRoundTripsEveryCrossingExactly) {
  const Probe probe = test::PaperProbe();
  ImageEntry im;
  im.image = 0;
  im.camera = 1;
  im.width = 4;
  im.height = 640;
  std::vector<std::vector<TruthCrossing>> columns(4);
  TruthCrossing a;
  a.v = 123.45678901234567;
  a.p_W = Eigen::Vector3d(1.0 / 3, 0, 150.0 + 1e-9);
  a.n_W = Eigen::Vector3d(0, 0, -1);  // facing the probe, which looks down +z
  TruthCrossing b = a;
  b.v = 200.125;
  b.flag = TruthFlag::kCameraOccluded;
  columns[1] = {b, a};  // the valid one second: it is still the primary
  columns[3] = {a};
  TruthWriter w(dir_);
  w.Append(im, columns, {}, probe, RigidTransform::Identity());
  EXPECT_FALSE(fs::exists(dir_ / "truth.csv"));  // nothing before Close
  w.Close();
  const auto back = ReadCrossings(dir_ / "crossings.csv", {im});
  ASSERT_EQ(back[0].size(), 4u);
  ASSERT_EQ(back[0][1].size(), 2u);
  EXPECT_EQ(back[0][1][0].flag, TruthFlag::kCameraOccluded);
  EXPECT_EQ(back[0][1][1].v, a.v);
  EXPECT_EQ(back[0][3][0].p_W, a.p_W);
  EXPECT_TRUE(back[0][0].empty());
  // truth.csv: one row per column, the primary crossing, -1 without one.
  std::ifstream t(dir_ / "truth.csv");
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(t, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[1].rfind("0,0,1,0,0,nan,-1,", 0), 0u);
  EXPECT_EQ(rows[2].rfind("0,0,1,1,2,123.45678901234567,0,", 0), 0u);
  // The laser at O, 1/3 mm to the side of the point's normal at 150 mm.
  const auto inc = IncidenceDeg(a, probe, 1, RigidTransform::Identity());
  EXPECT_NEAR(inc[0], RadToDeg(std::atan((1.0 / 3) / (150 + 1e-9))), 1e-9);
}

TEST_F(TruthFilesTest, GhostsRoundTripExactlyAndBadRowsAreRefusedWithTheirLine) {
  const Probe probe = test::PaperProbe();
  ImageEntry im;
  im.image = 0;
  im.camera = 1;
  im.width = 3;
  im.height = 100;
  cloud::GhostCrossing g;
  g.v = 41.123456789012345;
  g.p_W = Eigen::Vector3d(1.0 / 3, -2, 150.5);
  g.mirror_W = Eigen::Vector3d(4, 5.25, 149);
  g.mirror_part = 2;
  g.strength = 0.7;
  std::vector<std::vector<cloud::GhostCrossing>> ghosts(3);
  ghosts[2] = {g, g};
  ghosts[2][1].v = 90;
  TruthWriter w(dir_);
  w.Append(
      im, std::vector<std::vector<TruthCrossing>>(3), ghosts, probe, RigidTransform::Identity());
  w.Close();
  const auto back = ReadGhosts(dir_ / "ghosts.csv", {im});
  ASSERT_EQ(back[0].size(), 3u);
  EXPECT_TRUE(back[0][0].empty());
  ASSERT_EQ(back[0][2].size(), 2u);
  EXPECT_EQ(back[0][2][0].v, g.v);
  EXPECT_EQ(back[0][2][0].p_W, g.p_W);
  EXPECT_EQ(back[0][2][0].mirror_W, g.mirror_W);
  EXPECT_EQ(back[0][2][0].mirror_part, 2);
  EXPECT_EQ(back[0][2][0].strength, 0.7);
  EXPECT_EQ(back[0][2][1].v, 90);
  // An image without ghosts writes the header alone.
  TruthWriter none(dir_);
  none.Append(im, {}, {}, probe, RigidTransform::Identity());
  none.Close();
  EXPECT_TRUE(ReadGhosts(dir_ / "ghosts.csv", {im})[0][2].empty());
  const std::string header =
      "image,frame,camera,column,ghost,row,x_W,y_W,z_W,mirror_x_W,mirror_y_W,mirror_z_W,"
      "mirror_part,strength\n";
  auto write = [&](const std::string& row) {
    std::ofstream(dir_ / "ghosts.csv") << header << "0,0,1,0,0,5,0,0,0,0,0,0,0,1\n" << row;
  };
  auto refusal = [&](const std::string& row) {
    write(row);
    return test::ErrorOf([&] { ReadGhosts(dir_ / "ghosts.csv", {im}); });
  };
  write("0,0,1,1,0,99.5,0,0,0,0,0,0,0,1\n");  // the last row's edge is inside
  EXPECT_EQ(ReadGhosts(dir_ / "ghosts.csv", {im})[0][1].size(), 1u);
  EXPECT_NE(refusal("0,0,1,1,0,100,0,0,0,0,0,0,0,1\n").find("ghosts.csv:3"), std::string::npos);
  EXPECT_NE(refusal("1,0,1,1,0,5,0,0,0,0,0,0,0,1\n").find("unknown image"), std::string::npos);
  EXPECT_NE(refusal("0,0,1,3,0,5,0,0,0,0,0,0,0,1\n").find("out of range"), std::string::npos);
  EXPECT_NE(refusal("0,0,1,1,0,5,nan,0,0,0,0,0,0,1\n").find("not finite"), std::string::npos);
  EXPECT_NE(refusal("0,0,1,1,0,5,0,0,0,0,0,0,0,-1\n").find("strength"), std::string::npos);
  EXPECT_NE(refusal("0,0,1,1,0,5,0,0,0,0,0,0,1.5,1\n").find("mirror_part"), std::string::npos);
  EXPECT_NE(refusal("0,0,1,1,0,5\n").find("malformed"), std::string::npos);
}

TEST_F(TruthFilesTest, ManifestVersionOneIsReadWithoutGhostsAndOthersAreRefused) {
  Manifest m;
  m.near_mm = 71;
  m.far_mm = 242;
  m.ghosts = 12;
  WriteManifest(m, dir_ / "dataset.yaml");
  const Manifest r = ReadManifest(dir_ / "dataset.yaml");
  EXPECT_EQ(r.schema_version, 2);
  EXPECT_TRUE(r.KnowsGhosts());
  EXPECT_EQ(r.ghosts, 12u);
  m.schema_version = 1;  // as an older povscan wrote it: no ghosts key, no ghosts.csv
  WriteManifest(m, dir_ / "dataset.yaml");
  const Manifest old = ReadManifest(dir_ / "dataset.yaml");
  EXPECT_FALSE(old.KnowsGhosts());
  EXPECT_EQ(old.ghosts, 0u);
  EXPECT_EQ(std::count(DatasetFiles(1).begin(), DatasetFiles(1).end(), "ghosts.csv"), 0);
  EXPECT_EQ(std::count(DatasetFiles(2).begin(), DatasetFiles(2).end(), "ghosts.csv"), 1);
  m.schema_version = 3;
  WriteManifest(m, dir_ / "dataset.yaml");
  EXPECT_NE(test::ErrorOf([&] { ReadManifest(dir_ / "dataset.yaml"); }).find("schema version 3"),
            std::string::npos);
  // A count must be a whole number that fits.
  for (const char* bad : {"1e300", "2.5", "-1"}) {
    m.schema_version = 2;
    WriteManifest(m, dir_ / "dataset.yaml");
    std::ifstream in(dir_ / "dataset.yaml");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t at = text.find("ghosts: 12");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 10, std::string("ghosts: ") + bad);
    std::ofstream(dir_ / "dataset.yaml") << text;
    EXPECT_NE(test::ErrorOf([&] { ReadManifest(dir_ / "dataset.yaml"); }).find("ghosts"),
              std::string::npos)
        << bad;
  }
}

TEST_F(TruthFilesTest, CalibrationFileGivesTheTrueTriangulation) {
  Probe truth = test::PaperProbe();
  truth.cameras[1].distortion.k1 = -0.05;
  calib::WriteCalibration(TrueCalibration(truth), dir_ / "calibration.yaml");
  Manifest m;
  m.near_mm = truth.near_mm;
  m.far_mm = truth.far_mm;
  const Probe p = ProbeOf(calib::ReadCalibration(dir_ / "calibration.yaml"), m);
  for (int cam = 0; cam < 2; ++cam)
    for (double v : {100.25, 320.0, 600.75}) {
      const auto a = cloud::TriangulatePixel(truth, cam, 17.5, v);
      const auto b = cloud::TriangulatePixel(p, cam, 17.5, v);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (a) {
        EXPECT_LT((*a - *b).norm(), 1e-12);
      }
    }
  // OpenCV reads it as is.
  cv::FileStorage fs((dir_ / "calibration.yaml").string(), cv::FileStorage::READ);
  cv::Mat K;
  fs["cameras"][0]["K"] >> K;
  EXPECT_DOUBLE_EQ(K.at<double>(0, 0), truth.cameras[0].fx);
}

}  // namespace
}  // namespace povscan::dataset
