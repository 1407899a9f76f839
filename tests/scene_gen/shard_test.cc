// Shards of a scan's frames and image provenance records: the pure logic behind
// `povscan render --shard K/N` and the merge of shard folders.

#include "scene_gen/shard.h"

#include <gmock/gmock.h>

#include "core/error.h"
#include "scene_gen/povray_runner.h"
#include "scene_gen/provenance.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::scene_gen {
namespace {

using test::ErrorOf;
using ::testing::HasSubstr;

TEST(ShardTest, EveryFrameInExactlyOneShard) {
  for (int n = 1; n <= 7; ++n)
    for (int frames = 1; frames <= 23; ++frames) {
      int owned = 0;
      for (int k = 0; k < n; ++k) {
        int mine = 0;
        for (int f = 0; f < frames; ++f) mine += ShardSpec{k, n}.Owns(f);
        EXPECT_EQ(mine, (ShardSpec{k, n}.FramesOf(frames))) << k << "/" << n << " of " << frames;
        owned += mine;
      }
      EXPECT_EQ(owned, frames);
      for (int f = 0; f < frames; ++f) EXPECT_TRUE((ShardSpec{f % n, n}.Owns(f)));
    }
}

TEST(ShardTest, ParsesKOfN) {
  const ShardSpec s = ParseShard("2/4");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
  EXPECT_EQ(s.Name(), "2/4");
  EXPECT_EQ(ParseShard("0/1").count, 1);
}

TEST(ShardTest, BadValuesNameTheFlagAndValue) {
  EXPECT_THAT(ErrorOf([] { ParseShard("5/4"); }),
              HasSubstr("--shard: K must be in 0..3 (shards count from 0), got 5/4"));
  EXPECT_THAT(ErrorOf([] { ParseShard("4/4"); }), HasSubstr("got 4/4"));
  EXPECT_THAT(ErrorOf([] { ParseShard("-1/4"); }), HasSubstr("K must be in 0..3"));
  EXPECT_THAT(ErrorOf([] { ParseShard("0/0"); }), HasSubstr("N must be in 1..1000000, got 0/0"));
  for (const char* bad : {"3", "a/4", "1/b", "1.5/4", "1/4/2", "", "/"})
    EXPECT_THAT(ErrorOf([&] { ParseShard(bad); }), HasSubstr("--shard: expected K/N")) << bad;
  EXPECT_THAT(ErrorOf([] {
                CheckShardHasFrames({5, 6}, 3, "--shard");
              }),
              HasSubstr("--shard: shard 5/6 has no frames: the scan has only 3 frames"));
}

TEST(ShardTest, CoverNamesMissingDuplicateAndMixedShards) {
  EXPECT_NO_THROW(CheckShardCover({{2, 3}, {0, 3}, {1, 3}}, {"c", "a", "b"}));
  EXPECT_THAT(ErrorOf([] {
                CheckShardCover({{0, 3}, {2, 3}}, {"a", "c"});
              }),
              HasSubstr("shard 1/3 is missing (2 of 3 shard folders given)"));
  EXPECT_THAT(ErrorOf([] {
                CheckShardCover({{0, 2}, {1, 2}, {1, 2}}, {"a", "b", "b2"});
              }),
              HasSubstr("b2: shard 1/2 is given twice (also b)"));
  EXPECT_THAT(ErrorOf([] {
                CheckShardCover({{0, 2}, {1, 3}}, {"a", "b"});
              }),
              HasSubstr("b: is shard 1/3 but a is shard 0/2"));
}

TEST(ProvenanceTest, ParsesWhatTheRunnerWrites) {
  RenderJob job;
  job.scene_text = "#version 3.7;\n";
  job.width = 96;
  job.height = 128;
  job.first_row = 10;
  job.last_row = 20;
  RenderParams params;
  const ImageProvenance p = ParseProvenance(Provenance(job, params), "a.png.key");
  EXPECT_EQ(p.key, CacheKey(job, params));
  EXPECT_EQ(p.povray, PovrayVersion(params));
  EXPECT_EQ(p.templates, TemplatesKey());
  EXPECT_EQ(p.rows, "+SR11 +ER21");
  EXPECT_THAT(p.settings, HasSubstr("+W96 +H128"));
  EXPECT_THAT(p.settings, ::testing::Not(HasSubstr("+SR")));

  // Other rows (another image of the scan) mix; other settings do not.
  RenderJob other = job;
  other.first_row = 30;
  other.last_row = 40;
  const ImageProvenance q = ParseProvenance(Provenance(other, params), "b.png.key");
  EXPECT_FALSE(ProvenanceDifference(p, q));
  params.threads = 2;
  const ImageProvenance t = ParseProvenance(Provenance(job, params), "c.png.key");
  EXPECT_THAT(ProvenanceDifference(t, p).value_or(""), HasSubstr("render settings '"));
  ImageProvenance v = p;
  v.povray = "POV-Ray 3.8.0";
  EXPECT_THAT(ProvenanceDifference(v, p).value_or(""),
              HasSubstr("POV-Ray 'POV-Ray 3.8.0' against '" + p.povray + "'"));
  v = p;
  v.templates = "0123";
  EXPECT_THAT(ProvenanceDifference(v, p).value_or(""), HasSubstr("templates hash 0123 against"));
}

TEST(ProvenanceTest, DamagedRecordIsNamed) {
  EXPECT_THAT(ErrorOf([] { ParseProvenance("abc\npovray: X\n", "x.png.key"); }),
              HasSubstr("x.png.key: not a provenance record"));
  EXPECT_THAT(ErrorOf([] { ParseProvenance("", "y.png.key"); }), HasSubstr("y.png.key"));
}

}  // namespace
}  // namespace povscan::scene_gen
