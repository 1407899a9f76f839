#pragma once
// Generated test parts as scene files, and the strategy comparison over all of them (#18 s.4).
//
// A parts file:
//   random_moulds: { count: 20, seed: 1, ... }   # parts/random_mould.h's ranges
//   scene: { probe: ..., scan: { ... }, ... }     # every key of a scene file but `workpiece` and
//                                                 # `scan.region`, which each part sets
// Output folder:
//   DIR/part_NN/scene.yaml       the scene (a `povscan scan` of it works as of any scene file)
//   DIR/part_NN/feature_KK.stl   its features, one closed mesh each
//   DIR/parts.md                 every part's features
// and from `parts-study`:
//   DIR/part_NN/compare/         compare-strategies of the part (strategies.csv / .md)
//   DIR/parts_study.csv / .md    each part against #18's targets, and their distribution

#include <filesystem>
#include <string>
#include <vector>

#include "core/work_limits.h"
#include "pipeline/scan_job.h"
#include "pipeline/strategy_table.h"

namespace povscan::pipeline {

/// `povscan make-parts`: writes the parts file's random moulds as scene files (each loaded back
/// and checked as any scene file is, against `limits`). Refuses, before writing, a folder whose
/// part_NN holds another part. Returns the scene files in order.
std::vector<std::filesystem::path> MakeParts(const std::filesystem::path& parts_file,
                                             const std::filesystem::path& dir,
                                             const WorkLimits& limits = {});

/// The scene files of the parts `parts_file` draws, already in `dir` (nothing is written). Throws
/// Error naming the first part that is missing or is not the one the file draws.
std::vector<std::filesystem::path> FindParts(const std::filesystem::path& parts_file,
                                             const std::filesystem::path& dir);

/// One part's comparison.
struct PartResult {
  std::filesystem::path scene;
  StrategyVerdict verdict;
};

/// How `parts-study` gets each part's strategy rows.
enum class PartsStudyMode {
  kScan,      ///< compare-strategies on the part, rendered and reconstructed.
  kPredict,   ///< Predicted on the part's exact geometry (compare-strategies --predict).
  kTabulate,  ///< Read from DIR/part_NN/compare/, run before (compare-strategies --only NAME,
              ///< or a Slurm array per part).
};

/// What `parts-study` does with each part.
struct PartsStudyOptions {
  PartsStudyMode mode{PartsStudyMode::kScan};
  ScanOptions scan;  ///< For real scans: processes, progress, limits.
};

/// `povscan parts-study`: MakeParts, then compare-strategies on every part (every part's work
/// checked before the first renders), then DIR/parts_study.csv / .md. Returns the Markdown.
std::string RunPartsStudy(const std::filesystem::path& parts_file,
                          const std::filesystem::path& dir,
                          const PartsStudyOptions& options);

/// The study's CSV and Markdown from its parts' results (`predicted` says which kind of rows).
StrategyTables TabulatePartsStudy(const std::vector<PartResult>& parts, bool predicted);

}  // namespace povscan::pipeline
