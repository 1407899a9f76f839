// povscan benchmark's parts that need no render: the suite file (defaults and every refusal with
// its file:line), SHA-256 against the standard's test vectors and the dataset.sha256 listing, the
// pooling of a sweep's conditions and the ranking.

#include "dataset/benchmark.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "dataset/checksums.h"
#include "image_proc/image_file.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::dataset {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;

class BenchmarkTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("povscan_benchmark_test_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Write("v.yaml", "validate: {}\n");
    Write("s.yaml", "scan: {}\n");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(BenchmarkTest, Sha256MatchesTheStandardsTestVectors) {
  // FIPS 180-2, appendix B.1 and B.2, and the empty message.
  EXPECT_EQ(Sha256Text("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Text("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Text(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // A file bigger than one read buffer hashes as its text does.
  const std::string big(200000, 'x');
  EXPECT_EQ(Sha256File(Write("big.bin", big)), Sha256Text(big));
}

TEST_F(BenchmarkTest, ChecksumsListEachFileOnceSortedAndHashTheListing) {
  Write("b.txt", "bee\n");
  Write("a.txt", "ay\n");
  const std::string hash = WriteChecksums(dir_, {"b.txt", "a.txt", "./b.txt"});
  std::ifstream in(dir_ / kChecksumsFile);
  const std::string listing((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(listing, Sha256Text("ay\n") + "  a.txt\n" + Sha256Text("bee\n") + "  b.txt\n");
  EXPECT_EQ(hash, Sha256Text(listing));
  EXPECT_NE(ErrorOf([&] { WriteChecksums(dir_, {"missing.txt"}); }).find("missing.txt"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { WriteChecksums(dir_, {"../outside"}); }).find("inside its folder"),
            std::string::npos);
}

TEST_F(BenchmarkTest, AnImageIsHashedByItsPixelsRowByRow) {
  cv::Mat image(3, 4, CV_16UC1);
  for (int v = 0; v < 3; ++v)
    for (int u = 0; u < 4; ++u) image.at<uint16_t>(v, u) = static_cast<uint16_t>(1000 * v + u);
  image_proc::WriteImageFile(dir_ / "i.png", image);
  image_proc::WriteImageFile(dir_ / "i.tif", image);
  const std::string bytes(reinterpret_cast<const char*>(image.data), 3 * 4 * 2);
  EXPECT_EQ(Sha256Pixels(dir_ / "i.png"), Sha256Text(bytes));
  EXPECT_EQ(Sha256Pixels(dir_ / "i.tif"), Sha256Text(bytes));
  image.at<uint16_t>(2, 3) += 1;
  image_proc::WriteImageFile(dir_ / "j.png", image);
  EXPECT_NE(Sha256Pixels(dir_ / "j.png"), Sha256Text(bytes));
  // The listing uses the pixel hash for images.
  WriteChecksums(dir_, {"i.png"});
  std::ifstream in(dir_ / kChecksumsFile);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, Sha256Text(bytes) + "  i.png");
  Write("broken.png", "not an image");
  EXPECT_NE(ErrorOf([&] { Sha256Pixels(dir_ / "broken.png"); }).find("broken.png"),
            std::string::npos);
}

TEST_F(BenchmarkTest, ASuiteDefaultsToEveryBuiltInExtractor) {
  const BenchmarkSuite s = LoadBenchmarkSuite(
      Write("suite.yaml",
            "benchmark:\n  planar: { name: flat, config: v.yaml }\n"
            "  scans:\n    - { name: a, config: s.yaml, max_frames: 7 }\n    - { name: b, config: "
            "s.yaml }\n"));
  ASSERT_EQ(s.extractors.size(), image_proc::AllMethods().size());
  for (size_t i = 0; i < s.extractors.size(); ++i)
    EXPECT_EQ(s.extractors[i].method, image_proc::AllMethods()[i]);
  ASSERT_TRUE(s.planar);
  EXPECT_EQ(s.planar->name, "flat");
  EXPECT_EQ(s.planar->config, dir_ / "v.yaml");
  ASSERT_EQ(s.scans.size(), 2u);
  EXPECT_EQ(s.scans[0].max_frames, 7);
  EXPECT_FALSE(s.scans[1].max_frames);
}

TEST_F(BenchmarkTest, ABadSuiteIsRefusedNamingFileLineAndKey) {
  struct Case {
    std::string body, expected;
  };
  const std::vector<Case> cases = {
      {"  scans: [{ name: a, config: s.yaml, frames: 3 }]\n", "frames"},
      {"  scans: [{ name: a/b, config: s.yaml }]\n", "no entry name"},
      {"  scans: [{ name: a, config: s.yaml }, { name: a, config: s.yaml }]\n", "twice"},
      {"  scans: [{ name: a, config: nowhere.yaml }]\n", "no such file"},
      {"  scans: [{ name: a, config: s.yaml, max_frames: 0 }]\n", "max_frames"},
      {"  extractors: [cog, cog]\n  scans: [{ name: a, config: s.yaml }]\n", "twice"},
      {"  extractors: [sobel]\n  scans: [{ name: a, config: s.yaml }]\n", "sobel"},
      {"  extractors: []\n  scans: [{ name: a, config: s.yaml }]\n", "no extractor"},
      {"  planar: { name: p, config: v.yaml, max_frames: 3 }\n", "max_frames"},
      {"  datasets: []\n", "datasets"},
      {"  scans: []\n", "neither"},
  };
  for (const Case& c : cases) {
    const fs::path f = Write("bad.yaml", "benchmark:\n" + c.body);
    const std::string what = ErrorOf([&] { LoadBenchmarkSuite(f); });
    EXPECT_NE(what.find(f.string() + ":"), std::string::npos) << c.body << what;
    EXPECT_NE(what.find(c.expected), std::string::npos) << c.body << what;
  }
}

LeaderRow Row(const std::string& entry, const std::string& x, size_t n, double rms_mm) {
  LeaderRow r;
  r.entry = entry;
  r.extractor = x;
  r.samples = n;
  r.rms_mm = rms_mm;
  return r;
}

TEST_F(BenchmarkTest, PoolingWeighsBySamplesAndKeepsTheWorstP99) {
  LeaderRow a = Row("p", "cog", 100, 0.01), b = Row("p", "cog", 300, 0.03);
  a.bias_px = 0.1, b.bias_px = -0.1;
  a.rms_px = 0.2, b.rms_px = 0.4;
  a.p99_px = 0.5, b.p99_px = 0.9;
  a.false_rate = 0.1, b.false_rate = 0.3;
  a.dropout_rate = 0.0, b.dropout_rate = 0.2;
  const LeaderRow p = PoolConditions("p", "cog", {a, b});
  EXPECT_EQ(p.samples, 400u);
  EXPECT_NEAR(p.bias_px, (100 * 0.1 - 300 * 0.1) / 400, 1e-15);
  EXPECT_NEAR(p.rms_px, std::sqrt((100 * 0.04 + 300 * 0.16) / 400), 1e-15);
  EXPECT_NEAR(p.rms_mm, std::sqrt((100 * 1e-4 + 300 * 9e-4) / 400), 1e-15);
  EXPECT_EQ(p.p99_px, 0.9);
  EXPECT_NEAR(p.false_rate, 0.2, 1e-15);
  EXPECT_NEAR(p.dropout_rate, 0.1, 1e-15);
  EXPECT_FALSE(ErrorOf([] { PoolConditions("p", "cog", {}); }).empty());
}

TEST_F(BenchmarkTest, RanksWithinEachEntryBestFirstAndEmptyRowsLast) {
  std::vector<LeaderRow> rows = {Row("scan", "a", 10, 0.05),
                                 Row("flat", "a", 10, 0.02),
                                 Row("scan", "b", 0, 0.0),
                                 Row("scan", "c", 10, 0.01),
                                 Row("flat", "b", 10, 0.02)};
  rows[4].false_rate = 0.1;  // ties on RMS with flat/a, worse on false detections
  RankRows(&rows);
  std::vector<std::string> order;
  for (const auto& r : rows)
    order.push_back(r.entry + "/" + r.extractor + "/" + std::to_string(r.rank));
  EXPECT_EQ(order,
            (std::vector<std::string>{"scan/c/1", "scan/a/2", "scan/b/3", "flat/a/1", "flat/b/2"}));
}

}  // namespace
}  // namespace povscan::dataset
