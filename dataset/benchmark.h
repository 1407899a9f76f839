#pragma once
// The extractor benchmark (`povscan benchmark`, docs/benchmark.md): a suite file names a planar
// validation sweep and labelled scan datasets; every extractor of the suite (the built-ins and
// any plug-in) is scored on each with validate's metrics, and one leaderboard table gives the
// figures with each dataset's SHA-256, so that two people can see that they compared the same
// data.
//
//   benchmark:
//     extractors: [cog, gaussian, steger]     # default: every built-in method
//     planar: { name: planar, config: validate_planar.yaml }
//     scans:
//       - { name: freeform, config: sphere_on_plate.yaml, max_frames: 24 }
//       - { name: noisy_edges, config: step_block_noisy.yaml, max_frames: 24 }

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cloud/stripe_score.h"
#include "dataset/score.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::dataset {

/// One dataset of the suite.
struct BenchmarkEntry {
  std::string name;               ///< Its folder and its rows' `entry` (letters, digits, _ -).
  std::filesystem::path config;   ///< Validate file (planar) or scene file (scans), absolute.
  std::optional<int> max_frames;  ///< Scans: the frames rendered (default: the scene's own).
};

/// A suite file.
struct BenchmarkSuite {
  std::filesystem::path file;                           ///< The suite file, absolute.
  std::vector<image_proc::ExtractorChoice> extractors;  ///< Default: image_proc::AllMethods().
  std::optional<BenchmarkEntry> planar;                 ///< A `povscan validate` sweep.
  std::vector<BenchmarkEntry> scans;                    ///< `povscan dataset` scenes.
};

/// Reads a suite file (paths relative to it). Throws Error naming file:line:key for an unknown
/// key, a bad or repeated name, an empty suite, or an extractor that does not load.
BenchmarkSuite LoadBenchmarkSuite(const std::filesystem::path& file);

/// One extractor's figures on one dataset, as validate reports them.
struct LeaderRow : cloud::StripeFigures {
  std::string entry;      ///< The suite entry.
  std::string extractor;  ///< image_proc::ExtractorName.
  int rank{0};            ///< 1 = best of its entry (RankRows).
};

/// The row of a pooled score.
LeaderRow RowFromScore(const std::string& entry,
                       const std::string& extractor,
                       const cloud::StripeScore& score);

/// Pools one extractor's rows over the conditions of a sweep: samples summed, bias and RMS
/// (px, mm) weighted by samples, p99 the worst condition's, false and dropout rates the mean of
/// the conditions'. Throws Error if `conditions` is empty.
LeaderRow PoolConditions(const std::string& entry,
                         const std::string& extractor,
                         const std::vector<LeaderRow>& conditions);

/// Sets every row's rank within its entry: by 3D RMS, then the sum of the false and dropout
/// rates, then RMS px; a row without samples ranks last. Rows are reordered by entry, then rank.
void RankRows(std::vector<LeaderRow>* rows);

/// Every column of every image of `truth`'s dataset in `dir` extracted with `params`, from the
/// dataset's own files: the digital image (with a sensor model, normalised to its bit depth) or
/// the 16-bit render, within the image's rendered rows. Throws Error naming an image.
std::vector<image_proc::StripeProfile> ExtractDataset(const std::filesystem::path& dir,
                                                      const DatasetTruth& truth,
                                                      const image_proc::ExtractorParams& params);

/// The files that carry the data of a dataset of schema `version` (every image listed,
/// images.csv, poses.csv, calibration.yaml, truth.csv, crossings.csv, ghosts.csv from version 2;
/// not the extractor's output), relative to it.
std::vector<std::string> DatasetDataFiles(const std::vector<ImageEntry>& images,
                                          int version = kDatasetSchemaVersion);

/// What the leaderboard says about one dataset.
struct LeaderEntry {
  std::string name;    ///< The suite entry.
  std::string kind;    ///< "planar sweep" or "scan".
  std::string config;  ///< Its config file, as the suite names it.
  std::string sha256;  ///< SHA-256 of its dataset.sha256 listing (WriteChecksums).
  size_t images{0};    ///< Images in it.
};

/// Writes `dir`/leaderboard.md, leaderboard.csv and leaderboard.json: the entries with their
/// hashes, and `rows` (ranked) in one table. Throws Error naming a file.
void WriteLeaderboard(const std::vector<LeaderEntry>& entries,
                      const std::vector<LeaderRow>& rows,
                      const std::filesystem::path& dir);

}  // namespace povscan::dataset
