// The programs against LinuxCNC's own interpreter: rs274 (Debian's linuxcnc-uspace, installed by
// scripts/setup.sh) must run every program to its end, and its canonical moves must be the moves
// povscan meant.

#include "machining/gcode.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "core/error.h"
#include "machining/finishing.h"
#include "machining/roughing.h"

namespace povscan::machining {
namespace {

namespace fs = std::filesystem;

class GcodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("povscan_gcode_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    const auto rs = FindRs274();
    ASSERT_TRUE(rs) << "rs274 is not on PATH: scripts/setup.sh installs linuxcnc-uspace";
    rs274_ = *rs;
  }
  void TearDown() override { fs::remove_all(dir_); }

  Interpretation Run(const Toolpath& path, const std::string& name) {
    const fs::path ngc = dir_ / (name + ".ngc"), tbl = dir_ / "tools.tbl";
    std::ofstream(ngc) << WriteNgc(path, {"povscan test"});
    std::ofstream(tbl) << ToolTable({path.tool});
    return RunRs274(rs274_, ngc, tbl, 60);
  }

  fs::path dir_, rs274_;
};

// A small surface: a 20 x 16 mm plate at z = 5 with a bump and a pocket.
ToolSurface SmallPart() {
  ToolSurface s;
  s.z = HeightGrid::Over({Eigen::Vector2d(-10, -8), Eigen::Vector2d(10, 8)}, 0.25, 5, "");
  for (int j = 0; j < s.z.ny; ++j)
    for (int i = 0; i < s.z.nx; ++i) {
      const Eigen::Vector2d c = s.z.Centre(i, j);
      if (std::abs(c.x() - 4) < 3 && std::abs(c.y()) < 4) s.z.At(i, j) = 1;
      s.z.At(i, j) += static_cast<float>(std::exp(-(c + Eigen::Vector2d(5, 0)).squaredNorm() / 8));
    }
  s.hole.assign(s.z.Size(), 0);
  return s;
}

TEST_F(GcodeTest, FinishingProgramInterpretsToTheIntendedMoves) {
  FinishingParams p;
  p.tool = {ToolType::kBall, 3, 7};
  p.step_over = 1;
  const ToolSurface s = SmallPart();
  const FinishingResult f = PlanFinishing(s, p, s.z.Extent(), 12, 1'000'000, 2);
  const Interpretation run = Run(f.path, "finishing");
  EXPECT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_TRUE(run.millimetres);
  EXPECT_TRUE(run.program_end);
  ASSERT_EQ(run.tools, std::vector<int>{7});
  ASSERT_EQ(run.spindle.size(), 1u);
  EXPECT_DOUBLE_EQ(run.spindle[0], p.spindle_speed);
  // rs274 starts at X0 Y0 Z0: the first move is the retract, then povscan's moves one for one.
  ASSERT_EQ(run.moves.size(), f.path.moves.size() + 1);
  EXPECT_TRUE(run.moves[0].rapid);
  EXPECT_DOUBLE_EQ(run.moves[0].p.z(), 12);
  for (size_t k = 0; k < f.path.moves.size(); ++k) {
    const Move& a = run.moves[k + 1];
    const Move& b = f.path.moves[k];
    ASSERT_EQ(a.rapid, b.rapid) << k;
    ASSERT_LE((a.p - b.p).cwiseAbs().maxCoeff(), 0.6e-4) << k;
    if (!a.rapid) {
      ASSERT_NEAR(a.feed, b.feed, 1e-6) << k;
    }
  }
  const PathCheck check = CompareWithIntended(run, f.path);
  EXPECT_TRUE(check.equal) << check.first_difference;
  EXPECT_LE(check.max_deviation_mm, 0.6e-4);
}

TEST_F(GcodeTest, RoughingProgramInterpretsToTheIntendedMoves) {
  RoughingParams p;
  p.tool = {ToolType::kFlat, 4, 3};
  p.step_over = 1.5;
  p.step_down = 1.5;
  const ToolSurface s = SmallPart();
  const RoughingResult r = PlanRoughing(s, p, 0.3, 7, 12, 1'000'000, 2);
  ASSERT_GT(r.path.moves.size(), 20u);
  const Interpretation run = Run(r.path, "roughing");
  const PathCheck check = CompareWithIntended(run, r.path);
  EXPECT_EQ(run.exit_code, 0) << run.errors;
  EXPECT_TRUE(check.equal) << check.first_difference;
  EXPECT_EQ(check.moves_interpreted, r.path.moves.size());
}

TEST_F(GcodeTest, ADifferentPathIsCaught) {
  Toolpath path;
  path.name = "test";
  path.tool = {ToolType::kBall, 6, 1};
  path.spindle_speed = 8000;
  path.safe_z = 10;
  path.Rapid({1, 2, 10});
  path.Feed({1, 2, 3}, 200);
  path.Feed({4.12345, 2, 3}, 600);
  path.Retract();
  const Interpretation run = Run(path, "small");
  ASSERT_TRUE(CompareWithIntended(run, path).equal);
  EXPECT_NEAR(run.moves[3].p.x(), 4.1235, 1e-9);  // rounded to the program's 0.0001 mm
  Toolpath other = path;
  other.moves[2].p.x() += 0.001;
  const PathCheck c = CompareWithIntended(run, other);
  EXPECT_FALSE(c.equal);
  EXPECT_NE(c.first_difference.find("move 2"), std::string::npos) << c.first_difference;
  other = path;
  other.moves[2].feed = 500;
  EXPECT_FALSE(CompareWithIntended(run, other).equal);
}

TEST_F(GcodeTest, ABrokenProgramFailsInTheInterpreter) {
  const fs::path ngc = dir_ / "bad.ngc", tbl = dir_ / "tools.tbl";
  std::ofstream(ngc) << "G21 G90\nT5 M6\nG1 X1 Y1 Z1\nM30\n";  // no tool 5, no feed rate
  std::ofstream(tbl) << ToolTable({{ToolType::kBall, 6, 1}});
  const Interpretation run = RunRs274(rs274_, ngc, tbl, 60);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_NE(run.errors.find("tool"), std::string::npos) << run.errors;
}

TEST_F(GcodeTest, TwoInterpretersAtOnceKeepTheirOwnToolTables) {
  // LinuxCNC shares a tool table through $HOME/.tool.mmap; RunRs274 gives each run its own HOME.
  std::vector<Interpretation> runs(4);
  std::vector<std::thread> threads;
  for (int k = 0; k < 4; ++k)
    threads.emplace_back([&, k] {
      const fs::path ngc = dir_ / Str("p", k, ".ngc"), tbl = dir_ / Str("p", k, ".tbl");
      Toolpath path;
      path.name = Str("p", k);
      path.tool = {ToolType::kBall, 2.0 + k, 10 + k};
      path.spindle_speed = 5000;
      path.safe_z = 5;
      path.Rapid({0, 0, 5});
      path.Feed({1, 1, 1}, 100);
      path.Retract();
      std::ofstream(ngc) << WriteNgc(path);
      std::ofstream(tbl) << ToolTable({path.tool});
      runs[k] = RunRs274(rs274_, ngc, tbl, 60);
    });
  for (auto& t : threads) t.join();
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(runs[k].exit_code, 0) << runs[k].errors;
    EXPECT_EQ(runs[k].tools, std::vector<int>{10 + k});
  }
}

TEST(GcodeText, ProgramStatesUnitsModesToolSpindleAndEnd) {
  Toolpath path;
  path.name = "finishing";
  path.tool = {ToolType::kBall, 6, 2};
  path.spindle_speed = 12000;
  path.safe_z = 40;
  path.Rapid({-1, -2, 40});
  path.Feed({-1, -2, 3.00001}, 300);
  path.Retract();
  const std::string ngc = WriteNgc(path);
  for (const char* s : {"G21 G90 G17 G94 G40 G49 G80\n",
                        "T2 M6\n",
                        "G43 H2\n",
                        "S12000 M3\n",
                        "G0 Z40.0000\n",
                        "G0 X-1.0000 Y-2.0000 Z40.0000\n",
                        "G1 X-1.0000 Y-2.0000 Z3.0001 F300.0\n",
                        "M5\nM30\n"})
    EXPECT_NE(ngc.find(s), std::string::npos) << s << " not in\n" << ngc;
  EXPECT_EQ(ToolTable({path.tool}), "T2 P2 D6.0000 Z0 ;6 mm ball\n");
}

}  // namespace
}  // namespace povscan::machining
