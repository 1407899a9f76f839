// profiles.csv and point_errors.f32: round trips, atomic appearance, refusal of malformed files.

#include "cloud/scan_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace povscan::cloud {
namespace {

namespace fs = std::filesystem;

class ScanFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("povscan_scan_files_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

image_proc::StripeProfile Profile() {
  image_proc::StripeProfile p(4);
  p[0] = {12.123456, true, 0.5, 0.5};
  p[2] = {40.25, true, 0.25, 0.25};
  return p;
}

TEST_F(ScanFilesTest, ProfilesRoundTripWithTheirTruth) {
  const fs::path file = dir_ / "profiles.csv";
  std::vector<std::vector<TruthCrossing>> truth(4);
  truth[0] = {{12.1, TruthFlag::kValid, {}, 1}};
  truth[1] = {{30.0, TruthFlag::kLaserShadowed, {}, 1}};
  // Two valid crossings: the one nearer the extracted row is the one the camera sees.
  truth[2] = {{10.0, TruthFlag::kValid, {}, 1}, {40.3, TruthFlag::kValid, {}, 1}};
  {
    ProfileCsvWriter w(file);
    w.Append(0, 0, Profile(), truth);
    w.Append(0, 1, Profile(), {});
    EXPECT_FALSE(fs::exists(file)) << "a half-written file must not appear under its name";
    w.Close();
  }
  ASSERT_TRUE(fs::exists(file));
  const auto all = ReadProfiles(file);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].camera, 0);
  EXPECT_EQ(all[1].camera, 1);
  ASSERT_EQ(all[0].samples.size(), 4u);
  EXPECT_TRUE(all[0].samples[0].valid);
  EXPECT_NEAR(all[0].samples[0].v, 12.123456, 1e-5);
  EXPECT_FALSE(all[0].samples[1].valid);
  EXPECT_NEAR(all[0].truth_row[2], 40.3, 1e-5);
  EXPECT_EQ(all[0].truth_flag[1], static_cast<int>(TruthFlag::kLaserShadowed));
  EXPECT_EQ(all[0].truth_flag[3], -1);
  EXPECT_TRUE(std::isnan(all[0].truth_row[3]));
  EXPECT_EQ(all[1].truth_flag[0], -1);  // appended without the truth
  // The filter keeps only the images asked for.
  EXPECT_EQ(ReadProfiles(file, [](int, int cam) { return cam == 1; }).size(), 1u);
}

TEST_F(ScanFilesTest, EveryCellIsANumberForNumpy) {
  const fs::path file = dir_ / "profiles.csv";
  ProfileCsvWriter w(file);
  w.Append(3, 1, Profile(), {});
  w.Close();
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,camera,column,row,valid,peak,truth_row,truth_flag");
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::stringstream cells(line);
    int n = 0;
    for (std::string c; std::getline(cells, c, ','); ++n) {
      char* end = nullptr;
      std::strtod(c.c_str(), &end);  // "nan" too, as numpy.loadtxt and pandas read it
      EXPECT_EQ(*end, '\0') << line;
    }
    EXPECT_EQ(n, 8) << line;
  }
  EXPECT_EQ(rows, 4);
}

TEST_F(ScanFilesTest, MalformedProfilesAreRefusedWithTheLine) {
  const fs::path file = dir_ / "bad.csv";
  std::ofstream(file)
      << "frame,camera,column,row,valid,peak,truth_row,truth_flag\n0,0,0,1,1,0.5,nan,-1\n"
         "0,0,1,x,1,0.5,nan,-1\n";
  try {
    ReadProfiles(file);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
  std::ofstream(dir_ / "other.csv") << "a,b\n";
  EXPECT_THROW(ReadProfiles(dir_ / "other.csv"), Error);
  EXPECT_THROW(ReadProfiles(dir_ / "missing.csv"), Error);
}

TEST_F(ScanFilesTest, PointErrorsRoundTripAsFloat32) {
  const fs::path file = dir_ / "point_errors.f32";
  WritePointErrors({0.001, -0.25, std::nan("")}, file);
  EXPECT_EQ(fs::file_size(file), 12u);
  const auto e = ReadPointErrors(file);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_FLOAT_EQ(e[0], 0.001f);
  EXPECT_FLOAT_EQ(e[1], -0.25f);
  EXPECT_TRUE(std::isnan(e[2]));
  const auto every_2nd = ReadPointErrors(file, 2);  // the points ReadPlyEvery keeps at stride 2
  ASSERT_EQ(every_2nd.size(), 2u);
  EXPECT_FLOAT_EQ(every_2nd[0], 0.001f);
  EXPECT_TRUE(std::isnan(every_2nd[1]));
  EXPECT_TRUE(ReadPointErrors(dir_ / "none.f32").empty());
  std::ofstream(dir_ / "cut.f32") << "abcde";
  EXPECT_THROW(ReadPointErrors(dir_ / "cut.f32"), Error);
}

}  // namespace
}  // namespace povscan::cloud
