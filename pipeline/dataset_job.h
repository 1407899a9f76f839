#pragma once
// The dataset job (`povscan dataset`) and the scoring job (`povscan score`). A dataset is a scan
// folder (pipeline/scan_job.h: images, sensor images, profiles, cloud, report) with its answer
// key beside it (dataset/dataset_files.h, docs/dataset.md): the scan runs as `povscan scan` runs
// it, with one more observer that writes the truth of every image as it is extracted. Rerunning
// into a scan folder of the same scene reuses its images.

#include <filesystem>

#include "dataset/score.h"
#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// What a dataset run did.
struct DatasetSummary {
  ScanSummary scan;            ///< The scan behind it.
  dataset::Manifest manifest;  ///< What dataset.yaml says.
  size_t columns{0};           ///< Rows of truth.csv (sensor columns of every image).
  size_t crossings{0};         ///< Rows of crossings.csv.
  size_t ghosts{0};            ///< Rows of ghosts.csv (expected ghosts; 0 unless a part reflects).
};

/// Scans `config` into `dir` with `options` (as RunScan: the same work limits are checked before
/// anything renders) and writes the dataset's files. Throws Error for options a dataset cannot
/// have (no truth, a calibration estimate, a shard) naming the flag.
DatasetSummary RunDataset(const SceneConfig& config,
                          const std::filesystem::path& dir,
                          const ScanOptions& options);

/// Scores the profiles file `profiles` against the dataset in `dir`; writes score.json and
/// score.md into `out` only when everything was read and scored.
dataset::ProfileScore ScoreProfileFile(const std::filesystem::path& dir,
                                       const std::filesystem::path& profiles,
                                       const std::filesystem::path& out);

/// Scores the PLY cloud `ply` (x, y, z in the dataset's W) against the dataset in `dir`; writes
/// score.json and score.md into `out`.
dataset::CloudScore ScoreCloudFile(const std::filesystem::path& dir,
                                   const std::filesystem::path& ply,
                                   const std::filesystem::path& out,
                                   const dataset::CloudScoreParams& params = {});

}  // namespace povscan::pipeline
