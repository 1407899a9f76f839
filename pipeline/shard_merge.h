#pragma once
// Shard folders -> one scan folder: `povscan reconstruct SHARD_DIR... -o DIR`. Each shard folder
// was written by `povscan render CONFIG -o SHARD_DIR --shard K/N` (on any machine); the merge
// checks that the shards are 0..N-1 of one split, each once, of the same plan, completely
// rendered, and that every image was made by the same POV-Ray, templates and render settings;
// then it links (or copies) the images, their provenance and scenes into DIR, writes the whole
// scan's session and reconstructs DIR exactly as a single-machine scan: the same cloud.ply,
// outliers.csv, coverage.png and report.json, byte for byte, except the timings.

#include <filesystem>
#include <vector>

#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// What MergeShards did.
struct MergeSummary {
  int shards{0};                   ///< Shard folders merged.
  int images{0};                   ///< Images linked or copied into the merged folder.
  int copied{0};                   ///< Of them, copied (another file system than DIR's).
  ReconstructSummary reconstruct;  ///< The merged folder's reconstruction.
  /// A few lines for the terminal.
  std::string BriefReport(const std::filesystem::path& dir) const;
};

/// Merges `shards` (any order) into `dir` and reconstructs it with `options`. Throws Error naming
/// the folder or image: not a shard, not fully rendered, of another split or plan, a shard given
/// twice or missing, a frame in two shards or in none, an image missing or without provenance,
/// or an image whose provenance differs from the first image's.
MergeSummary MergeShards(const std::vector<std::filesystem::path>& shards,
                         const std::filesystem::path& dir,
                         const ScanOptions& options);

}  // namespace povscan::pipeline
