#include "scene_gen/shard.h"

#include "core/error.h"

namespace povscan::scene_gen {

std::string ShardSpec::Name() const { return Str(index, "/", count); }

ShardSpec ParseShard(const std::string& text, const std::string& source) {
  const size_t slash = text.find('/');
  double k = -1, n = -1;
  const bool numbers = slash != std::string::npos && ParseNumber(text.substr(0, slash), &k) &&
                       ParseNumber(text.substr(slash + 1), &n);
  POVSCAN_THROW_UNLESS(numbers && k == static_cast<int>(k) && n == static_cast<int>(n),
                       source,
                       "expected K/N (shard K of N, 0 <= K < N), got '",
                       text,
                       "'");
  POVSCAN_THROW_UNLESS(n >= 1 && n <= 1e6, source, "N must be in 1..1000000, got ", text);
  POVSCAN_THROW_UNLESS(k >= 0 && k < n,
                       source,
                       "K must be in 0..",
                       static_cast<int>(n) - 1,
                       " (shards count from 0), got ",
                       text);
  return {static_cast<int>(k), static_cast<int>(n)};
}

void CheckShardHasFrames(const ShardSpec& shard, int frames, const std::string& source) {
  POVSCAN_THROW_UNLESS(shard.FramesOf(frames) > 0,
                       source,
                       "shard ",
                       shard.Name(),
                       " has no frames: the scan has only ",
                       frames,
                       " frames, so use at most ",
                       frames,
                       " shards");
}

void CheckShardCover(const std::vector<ShardSpec>& shards, const std::vector<std::string>& names) {
  POVSCAN_THROW_UNLESS(
      !shards.empty() && shards.size() == names.size(), "merge", "no shard folders given");
  const int n = shards[0].count;
  std::vector<int> owner(n, -1);
  for (size_t i = 0; i < shards.size(); ++i) {
    POVSCAN_THROW_UNLESS(shards[i].count == n,
                         names[i],
                         "is shard ",
                         shards[i].Name(),
                         " but ",
                         names[0],
                         " is shard ",
                         shards[0].Name(),
                         ": shards of different splits cannot be merged");
    const int k = shards[i].index;
    POVSCAN_THROW_UNLESS(owner[k] < 0,
                         names[i],
                         "shard ",
                         shards[i].Name(),
                         " is given twice (also ",
                         owner[k] >= 0 ? names[owner[k]] : "",
                         "): its frames would be duplicated");
    owner[k] = static_cast<int>(i);
  }
  for (int k = 0; k < n; ++k)
    POVSCAN_THROW_UNLESS(owner[k] >= 0,
                         "merge",
                         "shard ",
                         ShardSpec{k, n}.Name(),
                         " is missing (",
                         shards.size(),
                         " of ",
                         n,
                         " shard folders given); its frames would be missing from the cloud");
}

}  // namespace povscan::scene_gen
