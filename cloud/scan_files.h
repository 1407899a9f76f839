#pragma once
// The files a scan writes beside its cloud (cloud.ply, ply_io.h), for readers in any language.
//
// DIR/profiles.csv holds the stripe profiles, one row per sensor column of
// every image, in image order (frame-major, camera-minor, then column):
//
//   frame,camera,column,row,valid,peak,truth_row,truth_flag
//
// row: the extracted subpixel row (nan where no stripe was found, valid = 0); peak: its intensity
// (full scale 1); truth_row, truth_flag: the column's true crossing (cloud/ground_truth.h) that the
// camera should see: the valid one nearest the extracted row, else the first; truth_flag is the
// TruthFlag code (0 valid, 1 out_of_range, 2 camera_occluded, 3 laser_shadowed, 4 grazing), -1
// and nan where the column has no crossing or the scan ran without the truth. Every cell is a
// number, so `numpy.loadtxt(f, delimiter=",", skiprows=1)` and `pandas.read_csv(f)` read it as is.

#include <filesystem>
#include <functional>
#include <vector>

#include "cloud/ground_truth.h"
#include "core/atomic_file.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// One image's profile as stored: the extracted samples and the truth per column.
struct StoredProfile {
  int frame{0}, camera{0};
  image_proc::StripeProfile samples;  ///< v, valid, peak per column (quality = peak).
  std::vector<float> truth_row;       ///< Per column; NaN without a crossing.
  std::vector<int> truth_flag;        ///< Per column; -1 without a crossing.
};

/// The crossing of `column` a camera should see (see the file comment), or null.
const TruthCrossing* SeenCrossing(const std::vector<TruthCrossing>& column,
                                  const image_proc::StripeSample& extracted);

/// Writes profiles.csv as images arrive: to a temporary file, renamed by Close(), so that a
/// finished-looking file is always complete.
class ProfileCsvWriter {
 public:
  /// Starts `file` (nothing appears under that name before Close()).
  explicit ProfileCsvWriter(std::filesystem::path file);
  /// Appends one image's rows; `truth` is per column or empty. Throws Error naming the file.
  void Append(int frame,
              int camera,
              const image_proc::StripeProfile& profile,
              const std::vector<std::vector<TruthCrossing>>& truth);
  /// Finishes the file. Throws Error naming the file if it cannot.
  void Close();

 private:
  StagedFile out_;  // removes the temporary file if Close() was never reached
};

/// Reads profiles.csv; keeps the images for which `keep(frame, camera)` is true (all if empty).
/// Throws Error naming the file and line for a malformed file.
std::vector<StoredProfile> ReadProfiles(const std::filesystem::path& file,
                                        const std::function<bool(int, int)>& keep = {});

/// Writes one float32 (little-endian) per point, in cloud order: DIR/point_errors.f32, the
/// signed error against the truth in mm, NaN where the camera ray meets no surface
/// (`numpy.fromfile(f, "<f4")`). Throws Error naming the file.
void WritePointErrors(const std::vector<double>& errors, const std::filesystem::path& file);

/// Appends to a point-error file as points arrive (same format), renamed into place by Close().
class PointErrorWriter {
 public:
  /// Starts `file`.
  explicit PointErrorWriter(std::filesystem::path file);
  /// Appends errors. Throws Error naming the file.
  void Append(const std::vector<double>& errors);
  /// Finishes the file.
  void Close();

 private:
  StagedFile out_;  // removes the temporary file if Close() was never reached
};

/// Reads a point-error file (empty if it does not exist), every `stride`-th value (the points a
/// decimated cloud kept: ReadPlyEvery), in pieces. Throws Error for a truncated file.
std::vector<float> ReadPointErrors(const std::filesystem::path& file, size_t stride = 1);

}  // namespace povscan::cloud
