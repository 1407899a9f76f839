// The machining job end to end on a small real scan (the small probe over a 16 mm slot, 33 frames
// through the real povray binary): programs accepted by LinuxCNC's rs274, no gouge, the analytic
// scallop, the report and pictures; and bad input refused with povscan::Error.

#include "pipeline/machine_job.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "machining/gcode.h"
#include "pipeline/scan_job.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

const fs::path kConfig = test::SourceDir() / "tests/pipeline/data/small_pocket.yaml";

class MachineJobTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("povscan_test_machine_job_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    ScanOptions so;
    so.progress = false;
    RenderScan(LoadSceneConfig(kConfig), *dir_ / "scan", so);
    ReconstructScan(*dir_ / "scan", so);
    summary_ = new MachineSummary(RunMachineJob(Options(*dir_ / "out")));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete summary_;
    delete dir_;
  }
  // A 3 mm ball at 0.5 mm step-over on 0.5 mm cells (the small probe's line samples are 0.5 mm
  // apart).
  static MachineOptions Options(const fs::path& out) {
    MachineOptions o;
    o.scan_dir = *dir_ / "scan";
    o.out_dir = out;
    o.tool = machining::Tool{machining::ToolType::kBall, 3, 1};
    o.step_over = 0.5;
    o.cell = 0.5;
    o.progress = false;
    return o;
  }
  static fs::path* dir_;
  static MachineSummary* summary_;
};
fs::path* MachineJobTest::dir_ = nullptr;
MachineSummary* MachineJobTest::summary_ = nullptr;

TEST_F(MachineJobTest, Rs274InterpretsEveryProgramAsIntended) {
  ASSERT_EQ(summary_->programs.size(), 2u);
  for (const ProgramSummary& p : summary_->programs) {
    EXPECT_TRUE(p.checked) << p.name << ": rs274 not found (scripts/setup.sh installs it)";
    EXPECT_EQ(p.rs274_exit, 0) << p.name;
    EXPECT_TRUE(p.interpreted_equal) << p.name << ": " << p.difference;
    EXPECT_TRUE(p.simulated_from_rs274) << p.name;
    EXPECT_GT(p.moves, 50u) << p.name;
    EXPECT_TRUE(fs::exists(p.file));
  }
}

TEST_F(MachineJobTest, NoGougeAndTheAnalyticScallop) {
  ASSERT_TRUE(summary_->scan_based && summary_->truth_based);
  const MachinedFigures& f = *summary_->scan_based;
  EXPECT_LE(f.gouge.max_mm, 0.02);
  EXPECT_EQ(f.gouge.cells_over, 0);
  EXPECT_EQ(f.rapid_cuts, 0);
  // 3 mm ball at 0.5 mm: h = 1.5 - sqrt(1.5^2 - 0.25^2) = 0.0210 mm.
  EXPECT_NEAR(summary_->scallop_analytic_mm, 1.5 - std::sqrt(2.25 - 0.0625), 1e-12);
  ASSERT_GT(f.scallop.cells, 1000);
  EXPECT_NEAR(f.scallop.max_mm, summary_->scallop_analytic_mm, 0.1 * summary_->scallop_analytic_mm);
  EXPECT_NEAR(f.scallop.mean_mm,
              summary_->scallop_mean_analytic_mm,
              0.1 * summary_->scallop_mean_analytic_mm);
  EXPECT_LE(f.seen_reachable.rms_mm, 0.05);
  // Roughing leaves about the allowance (0.3 mm) and the ridges between its rings.
  EXPECT_GT(f.roughing_left_mean_mm, 0.3);
  // The scan-based cutter locations lie within the scan's own point errors of the truth-based.
  ASSERT_TRUE(summary_->point_error_max_mm);
  EXPECT_GT(summary_->cl.points, 500);
  EXPECT_LE(summary_->cl.max_mm, *summary_->point_error_max_mm + 1e-4);
}

TEST_F(MachineJobTest, WritesTheReportDepthMapAndPictures) {
  const fs::path out = *dir_ / "out";
  std::ifstream in(out / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["programs"].size(), 2u);
  EXPECT_TRUE(j["programs"][1]["rs274"]["equal_to_intended"].get<bool>());
  EXPECT_DOUBLE_EQ(j["scan_based"]["gouge"]["max_mm"].get<double>(),
                   summary_->scan_based->gouge.max_mm);
  EXPECT_TRUE(j["scan_based"]["scallop"].contains("analytic_mm"));
  for (const auto& t : j["targets"]) EXPECT_TRUE(t["met"].get<bool>()) << t["name"];
  const machining::HeightGrid depth = machining::ReadDepthTiff(out / "depth" / "depth.tif");
  EXPECT_EQ(depth.nx, 56);  // 28 mm at 0.5 mm
  EXPECT_EQ(depth.ny, 32);
  EXPECT_TRUE(test::CompareMatrices(depth.origin, Eigen::Vector2d(-14, -8), 1e-9));
  for (const char* png : {"depth_map.png", "toolpath.png", "machined_minus_true.png"}) {
    const cv::Mat img = cv::imread((out / png).string());
    EXPECT_GT(img.cols, 900) << png;
  }
  std::ifstream md(out / "report.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_NE(text.find("deepest gouge"), std::string::npos);
  EXPECT_NE(text.find("exit 0, moves equal to the intended path"), std::string::npos);
}

TEST_F(MachineJobTest, ATooLargeToolLeavesTheSlotUnmachinedWithoutGouging) {
  MachineOptions o = Options(*dir_ / "big");
  // A coarser simulation (from a parameter file) keeps the 20 mm tools' sweeps quick.
  o.params_file = *dir_ / "big.yaml";
  std::ofstream(*o.params_file) << "simulation: { cell: 0.125 }\n";
  o.tool = machining::Tool{machining::ToolType::kBall, 20, 1};
  o.roughing_tool = machining::Tool{machining::ToolType::kFlat, 20, 2};
  const MachineSummary s = RunMachineJob(o);
  EXPECT_DOUBLE_EQ(s.sim_cell_mm, 0.125);
  ASSERT_FALSE(s.unmachined.empty());
  EXPECT_NE(s.unmachined[0].find("does not fit the pocket"), std::string::npos) << s.unmachined[0];
  EXPECT_LE(s.scan_based->gouge.max_mm, 0.02);
  // The slot's floor (z = 10) is never reached: the 20 mm flat stays above the rims.
  for (const ProgramSummary& p : s.programs) EXPECT_TRUE(p.interpreted_equal) << p.difference;
}

TEST_F(MachineJobTest, BadInputIsRefused) {
  // An empty scan.
  const fs::path empty = *dir_ / "empty";
  fs::create_directories(empty);
  fs::copy_file(*dir_ / "scan" / "session.json", empty / "session.json");
  cloud::WritePly({}, empty / "cloud.ply");
  MachineOptions o = Options(*dir_ / "o1");
  o.scan_dir = empty;
  try {
    RunMachineJob(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("the scan has no points"), std::string::npos) << e.what();
  }
  // A negative step-over, named by its flag.
  o = Options(*dir_ / "o2");
  o.step_over = -0.5;
  try {
    RunMachineJob(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--step-over"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be > 0, got -0.5"), std::string::npos);
  }
  // A cell so fine that the map would pass the limit: refused before it is allocated.
  o = Options(*dir_ / "o3");
  o.cell = 0.0005;
  try {
    RunMachineJob(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit"), std::string::npos) << e.what();
  }
  // Not a scan folder.
  o = Options(*dir_ / "o4");
  o.scan_dir = *dir_ / "nothing";
  EXPECT_THROW(RunMachineJob(o), Error);
}

}  // namespace
}  // namespace povscan::pipeline
