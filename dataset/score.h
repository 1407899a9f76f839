#pragma once
// Scoring anyone's stripe positions or point cloud against a dataset's truth (`povscan score`).
//
// A profiles file is CSV with a header naming its columns: image, column, row (required) and
// valid, confidence (optional, any order; no other column):
//
//   image,column,row,valid,confidence
//   0,17,312.4183,1,0.92
//
// image: the index of images.csv; column: 0 .. width-1; row: subpixel row (pixel centres at
// integers), finite and inside the image when valid; valid: 1 (default) or 0 (no stripe: row
// may then be empty or nan). At most one row per (image, column); a column the file does not
// report is a dropout. The metrics are `povscan validate`'s (cloud/stripe_score.h), with
// `povscan scan`'s stripe comparison (cloud/ground_truth.h CompareStripe) beside them.

#include <array>
#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "cloud/ground_truth.h"
#include "cloud/stripe_score.h"
#include "core/probe.h"
#include "dataset/dataset_files.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::dataset {

/// A dataset opened for scoring: its images, truth and the probe of its calibration.
struct DatasetTruth {
  Manifest manifest;                                                      ///< dataset.yaml.
  std::vector<ImageEntry> images;                                         ///< images.csv, by index.
  std::vector<std::vector<std::vector<cloud::TruthCrossing>>> crossings;  ///< Image, column.
  /// ghosts.csv per image and column; empty for a dataset that does not know its ghosts
  /// (manifest.KnowsGhosts()).
  std::vector<std::vector<std::vector<cloud::GhostCrossing>>> ghosts;
  Probe probe;  ///< From calibration.yaml and the manifest's range.
};

/// Reads DIR's dataset.yaml, images.csv, crossings.csv, ghosts.csv (schema version 2 on) and
/// calibration.yaml. Throws Error.
DatasetTruth OpenDataset(const std::filesystem::path& dir);

/// Reads a profiles file (see the file comment) into one profile per image of `images`, every
/// column unreported = not valid. Throws Error naming file:line for a malformed row, an unknown
/// image, a column out of range, a NaN or out-of-image row, a column reported twice.
std::vector<image_proc::StripeProfile> ReadProfileFile(const std::filesystem::path& file,
                                                       const std::vector<ImageEntry>& images);

/// As ReadProfileFile, from a stream; `name` stands for the file in messages.
std::vector<image_proc::StripeProfile> ParseProfileFile(std::istream& in,
                                                        const std::string& name,
                                                        const std::vector<ImageEntry>& images);

/// The profiles file's header line (with its newline), as WriteProfileFile writes it.
inline constexpr const char* kProfileFileHeader = "image,column,row,valid,confidence\n";
/// The rows of image `image`'s `profile` in the profiles-file format (see WriteProfileFile).
std::string ProfileFileRows(int image, const image_proc::StripeProfile& profile);

/// Writes `profiles` (one per image) in the profiles-file format, valid columns and the rest as
/// valid = 0, confidence = the sample's quality. Throws Error naming the file.
void WriteProfileFile(const std::vector<image_proc::StripeProfile>& profiles,
                      const std::filesystem::path& file);

/// The class a column is scored in: its first valid crossing's flag, else its first crossing's,
/// else none (index 5).
inline constexpr int kFlagClasses = 6;
/// The class's name: valid, out_of_range, camera_occluded, laser_shadowed, grazing, none.
const char* FlagClassName(int flag_class);

/// Every figure of a profile scoring.
struct ProfileScore {
  size_t images{0}, columns{0};  ///< Images scored and their sensor columns.
  cloud::StripeScore all;        ///< validate's metrics, every column.
  std::array<cloud::StripeScore, kFlagClasses> by_flag;  ///< The same per column class.
  std::array<size_t, kFlagClasses> columns_by_flag{};    ///< Columns per class.
  cloud::StripeComparison comparison;  ///< scan's stripe figures, ghost detections included.
  bool ghosts_known{false};  ///< The dataset says where ghosts are expected (schema 2 on).
};

/// Scores `profiles` against `truth` with `params` (validate's defaults: match 2 px).
ProfileScore ScoreProfiles(const std::vector<image_proc::StripeProfile>& profiles,
                           const DatasetTruth& truth,
                           const cloud::StripeScoreParams& params = {});

/// How a cloud is judged.
struct CloudScoreParams {
  double outlier_mm{0.5};   ///< |error| above this is an outlier (scan's threshold).
  double coverage_mm{0.5};  ///< A valid true point is covered with a cloud point this close.
};

/// Every figure of a cloud scoring.
struct CloudScore {
  size_t points{0};          ///< Cloud points.
  size_t truth_points{0};    ///< Valid true crossings.
  size_t covered{0};         ///< Of them, with a cloud point within coverage_mm.
  cloud::ErrorStats errors;  ///< Point-to-truth distances (no truth within reach: outlier).
  CloudScoreParams params;
  /// covered / truth_points (0 without truth).
  double Coverage() const;
};

/// Each point's distance to the true surface: to the plane (n_W) of the nearest valid true
/// crossing, NaN when none lies within 5 mm; and the coverage of the valid crossings.
CloudScore ScoreCloud(const std::vector<Eigen::Vector3d>& points,
                      const DatasetTruth& truth,
                      const CloudScoreParams& params = {});

/// score.json and score.md of a profile scoring of `input`, written into `out` together (both or
/// neither). Throws Error naming a file.
void WriteProfileScore(const ProfileScore& s,
                       const std::filesystem::path& input,
                       const std::filesystem::path& out);
/// The same for a cloud scoring.
void WriteCloudScore(const CloudScore& s,
                     const std::filesystem::path& input,
                     const std::filesystem::path& out);

}  // namespace povscan::dataset
