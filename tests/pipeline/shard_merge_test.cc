// Shards through the real povray binary: the small step block (6 frames, 12 images of 96 x 128)
// rendered in 3 shards and merged gives the single-machine cloud and report byte for byte; bad
// sets of shards and images of another provenance are refused by name.

#include "pipeline/shard_merge.h"

#include <gmock/gmock.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "pipeline/files.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::pipeline {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;
using ::testing::HasSubstr;

const fs::path kConfig = test::SourceDir() / "tests/pipeline/data/small_step.yaml";

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  EXPECT_TRUE(in.good()) << p;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// report.json without what depends on timing and the process layout.
nlohmann::json DeterministicReport(const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(Bytes(dir / "report.json"));
  for (const char* k :
       {"render_seconds", "reconstruct_seconds", "wall_seconds", "frames_per_second", "render"})
    j.erase(k);
  for (const char* k : {"render_processes", "povray_cpu_utilisation"}) j["scan"].erase(k);
  return j;
}

class ShardMergeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("povscan_test_shard_merge_" + std::to_string(getpid())));
    fs::remove_all(*dir_);
    ScanOptions o;
    o.progress = false;
    const SceneConfig c = LoadSceneConfig(kConfig);
    RunScan(c, *dir_ / "local", o);
    for (int k = 0; k < 3; ++k) {
      o.shard = scene_gen::ShardSpec{k, 3};
      RenderScan(c, Shard(k), o);
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Shard(int k) { return *dir_ / ("shard" + std::to_string(k)); }
  static std::vector<fs::path> AllShards() { return {Shard(2), Shard(0), Shard(1)}; }
  static ScanOptions Quiet() {
    ScanOptions o;
    o.progress = false;
    return o;
  }
  static fs::path* dir_;
};
fs::path* ShardMergeTest::dir_ = nullptr;

TEST_F(ShardMergeTest, ShardsHoldTheirFramesOnly) {
  for (int k = 0; k < 3; ++k) {
    const ScanSession s = ReadSession(Shard(k));
    ASSERT_TRUE(s.shard);
    EXPECT_EQ(s.shard->Name(), Str(k, "/3"));
    EXPECT_EQ(s.frames.size(), 6u);  // the whole plan
    ASSERT_EQ(s.images.size(), 4u);  // frames k and k + 3, two cameras each
    for (const auto& im : s.images) {
      EXPECT_EQ(im.frame % 3, k);
      EXPECT_TRUE(fs::exists(Shard(k) / im.file));
    }
    ASSERT_TRUE(s.provenance);
    EXPECT_THAT(s.provenance->povray, HasSubstr("POV-Ray"));
    EXPECT_THAT(s.provenance->settings, HasSubstr("+W96 +H128"));
    EXPECT_EQ(s.provenance->rows, "");
  }
}

TEST_F(ShardMergeTest, MergedEqualsTheSingleMachineRun) {
  const fs::path out = *dir_ / "merged";
  const MergeSummary m = MergeShards(AllShards(), out, Quiet());
  EXPECT_EQ(m.shards, 3);
  EXPECT_EQ(m.images, 12);
  const fs::path local = *dir_ / "local";
  for (const char* f : {"cloud.ply",
                        "outliers.csv",
                        "coverage.png",
                        "frames.csv",
                        "profiles.csv",
                        "point_errors.f32"})
    EXPECT_TRUE(Bytes(out / f) == Bytes(local / f)) << f << " differs";
  EXPECT_GT(fs::file_size(out / "cloud.ply"), 1000u);
  EXPECT_EQ(DeterministicReport(out), DeterministicReport(local));
  EXPECT_GT(m.reconstruct.points, 100u);
  const ScanSession s = ReadSession(out);
  EXPECT_FALSE(s.shard);
  EXPECT_EQ(s.images.size(), 12u);
  EXPECT_EQ(s.render.rendered, 12);
  // The merged folder is a scan folder like any other.
  const ReconstructSummary again = ReconstructScan(out, Quiet());
  EXPECT_EQ(again.points, m.reconstruct.points);
  EXPECT_TRUE(Bytes(out / "cloud.ply") == Bytes(local / "cloud.ply"));
}

TEST_F(ShardMergeTest, BadSetsOfShardsAreRefused) {
  const fs::path out = *dir_ / "bad";
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), Shard(2)}, out, Quiet());
              }),
              HasSubstr("shard 1/3 is missing (2 of 3 shard folders given)"));
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), Shard(1), Shard(1)}, out, Quiet());
              }),
              HasSubstr("shard 1/3 is given twice"));
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), *dir_ / "local"}, out, Quiet());
              }),
              HasSubstr("local: is not a shard folder"));
  EXPECT_THAT(ErrorOf([&] { MergeShards(AllShards(), Shard(1), Quiet()); }),
              HasSubstr("--out: " + Shard(1).string() + " is one of the shard folders"));
  EXPECT_THAT(ErrorOf([&] { ReconstructScan(Shard(1), Quiet()); }),
              HasSubstr("holds shard 1/3 of a scan only"));
}

TEST_F(ShardMergeTest, ShardOfAnotherPlanOrUnfinishedIsRefused) {
  const fs::path copy = *dir_ / "copy1";
  fs::remove_all(copy);
  fs::copy(Shard(1), copy, fs::copy_options::recursive);
  ScanSession s = ReadSession(copy);
  s.status = "planned";
  WriteSession(s, copy);
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), copy, Shard(2)}, *dir_ / "bad", Quiet());
              }),
              HasSubstr("copy1: shard 1/3 has not finished rendering (status 'planned')"));
  s.status = "rendered";
  s.frames[4].location_T.z += 1;
  WriteSession(s, copy);
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), copy, Shard(2)}, *dir_ / "bad", Quiet());
              }),
              HasSubstr("copy1: shard 1/3 was planned differently from " + Shard(0).string() +
                        " (session.json 'frames' differs)"));
}

TEST_F(ShardMergeTest, ImagesOfAnotherProvenanceAreNotMixed) {
  const fs::path copy = *dir_ / "copy2";
  fs::remove_all(copy);
  fs::copy(Shard(2), copy, fs::copy_options::recursive);
  // Frame 5 camera 0 "rendered by another POV-Ray": the first such image is named.
  const fs::path key = copy / "images/f000005_cam0.png.key";
  std::string text = ReadText(key);
  const size_t at = text.find("povray: ") + 8;
  text.insert(at, "other ");
  WriteText(key, text);
  const std::string e = ErrorOf([&] {
    MergeShards({Shard(0), Shard(1), copy}, *dir_ / "bad", Quiet());
  });
  EXPECT_THAT(
      e,
      HasSubstr((copy / "images/f000005_cam0.png").string() + ": rendered differently from " +
                (Shard(0) / "images/f000000_cam0.png").string() + ": POV-Ray 'other POV-Ray"));
  fs::remove(key);
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), Shard(1), copy}, *dir_ / "bad", Quiet());
              }),
              HasSubstr("f000005_cam0.png.key: missing: the image has no provenance"));
  fs::remove(copy / "images/f000002_cam1.png");
  EXPECT_THAT(ErrorOf([&] {
                MergeShards({Shard(0), Shard(1), copy}, *dir_ / "bad", Quiet());
              }),
              HasSubstr("f000002_cam1.png: missing; rerun its shard's render"));
}

TEST(ShardRenderTest, MoreShardsThanFramesAreRefused) {
  ScanOptions o;
  o.progress = false;
  o.shard = scene_gen::ShardSpec{6, 7};
  const fs::path dir = test::TempDir("shard_too_many");
  EXPECT_THAT(ErrorOf([&] { RenderScan(LoadSceneConfig(kConfig), dir, o); }),
              HasSubstr("--shard: shard 6/7 has no frames: the scan has only 6 frames"));
  EXPECT_THAT(ErrorOf([&] { RunScan(LoadSceneConfig(kConfig), dir, o); }),
              HasSubstr("--shard: only 'povscan render' renders a shard"));
}

}  // namespace
}  // namespace povscan::pipeline
