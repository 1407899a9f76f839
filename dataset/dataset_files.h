#pragma once
// The files of a labelled dataset (docs/dataset.md gives every field, its unit and its frame):
//
//   DIR/dataset.yaml        the manifest: schema and version, counts, cameras, range, sensor
//   DIR/images.csv          one row per image: its frame, camera, files, rows and noise seed
//   DIR/poses.csv           one row per laser frame: trigger time, X_WP (3x4) and V+ location
//   DIR/calibration.yaml    the true calibration, cv::FileStorage (calib/calibration_file.h)
//   DIR/truth.csv           one row per sensor column of every image (dataset/truth_files.h)
//   DIR/crossings.csv       every true crossing of every column
//   DIR/ghosts.csv          every expected ghost (the stripe mirrored in a shiny part; version 2)
//   DIR/extractor_profiles.csv   the built-in extractor's output in `povscan score`'s format
//
// "W" in a dataset is the part's frame: the world without a rotary table, the table's frame T
// with one (the frame the cloud and the truth are in).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "calib/calibration_file.h"
#include "core/pose.h"
#include "core/probe.h"

namespace povscan::dataset {

/// dataset.yaml's schema name and the version this build writes. Version 2 added ghosts.csv
/// and the `ghosts` count; version 1 datasets are still read (their ghosts are unknown).
inline constexpr const char* kDatasetSchema = "povscan.dataset";
inline constexpr int kDatasetSchemaVersion = 2;
/// The oldest version this build reads.
inline constexpr int kOldestDatasetSchemaVersion = 1;

/// One image of a dataset: a row of images.csv.
struct ImageEntry {
  int image{0};             ///< 0-based index: the `image` of truth.csv, crossings.csv, profiles.
  int frame{0};             ///< Its laser frame (poses.csv).
  int camera{0};            ///< Camera index (calibration.yaml's cameras[camera]).
  std::string render;       ///< The 16-bit linear render, relative to the dataset folder.
  std::string digital;      ///< With a sensor model: the digital image at its bit depth; else "".
  int width{0}, height{0};  ///< Sensor size, px.
  int first_row{0}, last_row{0};  ///< Rows rendered (the window of interest); others are black.
  uint64_t noise_seed{0};         ///< The image's seed given to the sensor model (0: no model).
};

/// One laser frame: a row of poses.csv.
struct FrameEntry {
  int frame{0};                                     ///< 0-based index.
  double time_s{0};                                 ///< Trigger time from the start of the scan.
  int pass{0};                                      ///< Raster pass or spiral turn.
  double table_deg{0};                              ///< Rotary-table angle (0 without a table).
  RigidTransform X_WP{RigidTransform::Identity()};  ///< The probe in the part's frame W.
  VPlusLocation location;                           ///< X_WP as a V+ location (mm, deg, Z-Y-Z).
  VPlusLocation robot_location;  ///< The probe in the robot's world (differs with a table).
};

/// The manifest, dataset.yaml.
struct Manifest {
  int schema_version{kDatasetSchemaVersion};  ///< kDatasetSchemaVersion when written.
  std::string config;                         ///< The scene file the dataset was rendered from.
  std::string extractor;                      ///< The extractor of extractor_profiles.csv.
  int frames{0}, images{0};                   ///< Counts.
  std::vector<std::string> cameras;           ///< Camera names, by index.
  double near_mm{0}, far_mm{0};  ///< The probe's measuring range along z_P (triangulation).
  double grazing_deg{85};        ///< Incidence past which the truth says grazing.
  bool sensor_model{false};      ///< True if images.csv lists digital images.
  int bit_depth{16};             ///< Digital images' bit depth (with a sensor model).
  uint64_t sensor_seed{0};       ///< The sensor model's base seed (`sensor.seed`).
  size_t columns{0};             ///< Rows of truth.csv: every sensor column of every image.
  size_t crossings{0};           ///< Rows of crossings.csv: every crossing of every column.
  size_t ghosts{0};              ///< Rows of ghosts.csv: every expected ghost (version 2 on).
  /// True if the dataset says where ghosts are expected (version 2 on; 0 ghosts is an answer).
  bool KnowsGhosts() const { return schema_version >= 2; }
};

/// The files of a dataset of schema `version` besides dataset.yaml, as its `files:` block lists
/// them.
const std::vector<std::string>& DatasetFiles(int version = kDatasetSchemaVersion);

/// Writes `m` to `file` as YAML. Throws Error naming the file.
void WriteManifest(const Manifest& m, const std::filesystem::path& file);
/// Reads dataset.yaml; throws Error (file:line key) for another schema or version, a missing or
/// malformed key, or an unknown one.
Manifest ReadManifest(const std::filesystem::path& file);

/// Writes images.csv. Throws Error naming the file.
void WriteImages(const std::vector<ImageEntry>& images, const std::filesystem::path& file);
/// Reads images.csv; rows must be in index order. Throws Error naming file:line.
std::vector<ImageEntry> ReadImages(const std::filesystem::path& file);

/// Writes poses.csv (full double precision). Throws Error naming the file.
void WriteFrames(const std::vector<FrameEntry>& frames, const std::filesystem::path& file);

/// The calibration file's contents for `probe` itself: the answer key (true K, distortion,
/// camera poses X_PC, laser plane and tool transform X_FP).
calib::ProbeCalibration TrueCalibration(const Probe& probe);

/// The probe a dataset triangulates with, from its calibration.yaml and manifest (the range).
Probe ProbeOf(const calib::ProbeCalibration& calibration, const Manifest& manifest);

}  // namespace povscan::dataset
