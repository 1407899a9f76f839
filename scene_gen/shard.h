#pragma once
// Shards: a scan's frames split deterministically over N machines (`povscan render --shard K/N`),
// and the check that a set of shards covers a scan exactly once before they are merged. Pure
// logic: nothing here renders or reads files.

#include <string>
#include <vector>

namespace povscan::scene_gen {

/// Shard `index` (0-based) of `count`: frame f belongs to shard f mod count. Round robin rather
/// than contiguous blocks, so that each shard gets frames from every pass (the cost of a frame
/// follows its light band, which changes along the scan) and the shards finish together.
struct ShardSpec {
  int index{0};  ///< K, 0 <= K < count (a Slurm array's $SLURM_ARRAY_TASK_ID).
  int count{1};  ///< N >= 1 shards in all.
  /// True when frame `frame` (0-based) is this shard's.
  bool Owns(int frame) const { return frame % count == index; }
  /// The frames of a scan of `frames` frames this shard owns.
  int FramesOf(int frames) const {
    return frames > index ? (frames - index + count - 1) / count : 0;
  }
  /// "K/N", as the flag gives it.
  std::string Name() const;
};

/// Parses "K/N" (0 <= K < N, N >= 1). Throws Error naming `source` (the flag) and the value.
ShardSpec ParseShard(const std::string& text, const std::string& source = "--shard");

/// Throws Error unless `shard` leaves it at least one of a scan's `frames` frames, naming `source`.
void CheckShardHasFrames(const ShardSpec& shard, int frames, const std::string& source);

/// Checks that `shards` (the shard of each folder in `names`, same order) are shards 0..N-1 of one
/// N, each exactly once. Throws Error naming the folder whose count differs, the shard given twice
/// (both folders) or the first shard missing.
void CheckShardCover(const std::vector<ShardSpec>& shards, const std::vector<std::string>& names);

}  // namespace povscan::scene_gen
