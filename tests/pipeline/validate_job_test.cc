// The validation sweep end to end through povray, on a small sweep.

#include "pipeline/validate_job.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;

const ValidateRow& Find(const std::vector<ValidateRow>& rows,
                        const std::string& ex,
                        const std::string& noise,
                        double skew,
                        int avg) {
  for (const auto& r : rows)
    if (r.extractor == ex && r.condition.noise == noise && r.condition.skew_deg == skew &&
        r.condition.average_px == avg)
      return r;
  throw std::runtime_error("no such row");
}

TEST(ValidateJobTest, SmallSweepMeetsTheTargetsAndShowsOGormansEffect) {
  const auto dir = test::TempDir("validate");
  const auto rows =
      RunValidation(test::SourceDir() / "tests/pipeline/data/validate_small.yaml", dir);
  // Conditions: base, industrial_cmos, skew 10, average 16, skew 10 x average 16 = 5; 4 extractors.
  ASSERT_EQ(rows.size(), 20u);
  // Noise-free: the best extractor within 0.02 px RMS and 0.01 px bias (issue targets).
  const auto& g = Find(rows, "gaussian", "none", 0, 1);
  EXPECT_EQ(g.samples, 80u);
  EXPECT_LT(g.rms_px, 0.02);
  EXPECT_LT(std::abs(g.bias_px), 0.01);
  EXPECT_EQ(g.false_rate, 0);
  EXPECT_EQ(g.dropout_rate, 0);
  // The default sensor preset at mid-range: within the paper's 0.031 mm.
  double best_mm = 1e9;
  for (const char* ex : {"cog", "gaussian", "steger", "ogorman"})
    best_mm = std::min(best_mm, Find(rows, ex, "industrial_cmos", 0, 1).rms_mm);
  EXPECT_LT(best_mm, 0.031);
  // O'Gorman: averaging along a skewed stripe spreads the sampling phase and the error falls; at
  // skew 0 every column has the same phase and averaging does not help.
  const auto& skew1 = Find(rows, "ogorman", "none", 10, 1);
  const auto& skew16 = Find(rows, "ogorman", "none", 10, 16);
  const auto& flat1 = Find(rows, "ogorman", "none", 0, 1);
  const auto& flat16 = Find(rows, "ogorman", "none", 0, 16);
  EXPECT_LT(skew16.rms_px, 0.6 * skew1.rms_px);
  EXPECT_GT(flat16.rms_px, 0.9 * flat1.rms_px);
  EXPECT_EQ(skew16.samples, 5u);  // 80 columns in blocks of 16
  for (const char* f : {"validation.csv",
                        "validation.md",
                        "error_vs_noise.png",
                        "error_vs_skew.png",
                        "grid_ogorman.png"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "validation.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "extractor,noise,stripe_sigma_mm,slope_deg,albedo,skew_deg,average_px,samples,bias_px,"
            "rms_px,p99_px,false_rate,dropout_rate,rms_mm");
}

TEST(ValidateJobTest, ReportNamesTheNoiseFreeRowAndOnlyTheSweptAxes) {
  const auto dir = test::TempDir("validate_noisy_base");
  std::ofstream(dir / "v.yaml")
      << "validate:\n  probe: " << (test::SourceDir() / "examples/probes/paper_probe.yaml").string()
      << "\n  base: { noise: high }\n  sweeps: { noise: [none], albedo: [0.3] }\n"
         "  extractors: [cog, gaussian]\n  columns: [200, 239]\n  repeats: 1\n";
  const auto rows = RunValidation(dir / "v.yaml", dir / "out");
  ASSERT_EQ(rows.size(), 6u);  // base (high), noise none, albedo 0.3; two extractors
  const ValidateRow* clean = nullptr;
  for (const auto& r : rows)
    if (r.condition.noise == "none" && (!clean || r.rms_px < clean->rms_px)) clean = &r;
  ASSERT_NE(clean, nullptr);
  std::ifstream in(dir / "out/validation.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The target line reports the noise-free row, not the (noisy) base condition.
  std::ostringstream expect;
  expect << std::fixed << std::setprecision(4) << "Noise-free, base condition: best extractor `"
         << clean->extractor << "`, RMS " << clean->rms_px << " px";
  EXPECT_NE(md.find(expect.str()), std::string::npos) << md;
  EXPECT_NE(md.find("## noise"), std::string::npos);
  EXPECT_NE(md.find("## albedo"), std::string::npos);
  EXPECT_EQ(md.find("## slope_deg"), std::string::npos) << "an axis that was not swept";
}

TEST(ValidateJobTest, BadSweepIsRefused) {
  const auto dir = test::TempDir("bad");
  std::ofstream(dir / "v.yaml") << "validate:\n  probe: "
                                << (test::SourceDir() / "examples/probes/paper_probe.yaml").string()
                                << "\n  sweeps: { noise: [none, loud] }\n";
  try {
    RunValidation(dir / "v.yaml", dir / "out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("noise 'loud'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v.yaml:3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace povscan::pipeline
