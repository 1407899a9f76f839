#pragma once
// povscan benchmark (docs/benchmark.md): every extractor of a suite file (dataset/benchmark.h),
// and any plug-in given, scored on the suite's planar validation sweep and on its scan datasets
// with validate's metrics; one leaderboard with each dataset's SHA-256. The sweep runs as
// `povscan validate` runs it, the datasets as `povscan dataset` writes them (a rerun reuses their
// images); each scan extractor then reads the dataset's own image files, as a user's tool would.

#include <filesystem>
#include <optional>
#include <vector>

#include "core/work_limits.h"
#include "dataset/benchmark.h"

namespace povscan::pipeline {

/// How a benchmark runs besides its suite file.
struct BenchmarkOptions {
  std::vector<image_proc::ExtractorChoice> plugins;  ///< Scored after the suite's extractors.
  WorkLimits limits;             ///< Every sweep, plan and extraction is checked against these.
  bool progress{true};           ///< Progress on stderr.
  std::optional<int> processes;  ///< Overrides the scenes' `render.processes`.
};

/// What a benchmark found.
struct BenchmarkSummary {
  std::vector<dataset::LeaderEntry> entries;  ///< The datasets, in suite order.
  std::vector<dataset::LeaderRow> rows;       ///< Ranked (dataset::RankRows).
};

/// Runs the suite `suite` into `dir` (one folder per entry) and writes dir/leaderboard.{md,csv,
/// json}. Throws Error naming the flag for a plug-in named twice, or any entry's error.
BenchmarkSummary RunBenchmark(const std::filesystem::path& suite,
                              const std::filesystem::path& dir,
                              const BenchmarkOptions& options);

}  // namespace povscan::pipeline
