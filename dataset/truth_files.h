#pragma once
// The answer key of a dataset: the exact stripe of every sensor column of every image
// (cloud/ground_truth.h's TrueStripe), for readers in any language.
//
// DIR/truth.csv: one row per sensor column of every image, in image order, then column:
//   image,frame,camera,column,crossings,row,flag,x_P,y_P,z_P,x_W,y_W,z_W,nx_W,ny_W,nz_W,
//   laser_incidence_deg,camera_incidence_deg,irradiance
// for the column's primary crossing: the first valid one, else the first; `crossings` counts
// them all, flag -1 and NaN everywhere without one. DIR/crossings.csv has the same fields with
// `crossing` (0-based, nearest the laser first) instead of `crossings`, one row per crossing, so
// that a method reporting several peaks per column can be matched with each. Flags: 0 valid,
// 1 out_of_range, 2 camera_occluded, 3 laser_shadowed, 4 grazing. DIR/ghosts.csv has one row
// per expected ghost (cloud/ghost_truth.h: the camera sees a lit point mirrored in a shiny part):
//   image,frame,camera,column,ghost,row,x_W,y_W,z_W,mirror_x_W,mirror_y_W,mirror_z_W,
//   mirror_part,strength
// (a header alone when no part reflects). All cells are numbers:
// `numpy.loadtxt(f, delimiter=",", skiprows=1)` or `pandas.read_csv(f)`.

#include <filesystem>
#include <vector>

#include "cloud/ghost_truth.h"
#include "cloud/ground_truth.h"
#include "core/atomic_file.h"
#include "core/probe.h"
#include "dataset/dataset_files.h"

namespace povscan::dataset {

/// The code of `flag` in the files (TruthFlag's value; -1 stands for no crossing).
int FlagCode(cloud::TruthFlag flag);

/// The laser's and the camera's incidence angles at `c`, degrees from the outward normal: the
/// angle between n_W and the direction to the laser origin O (resp. the camera centre) of
/// camera `cam` with the probe at X_WP. Above 90: the point faces away.
std::array<double, 2> IncidenceDeg(const cloud::TruthCrossing& c,
                                   const Probe& probe,
                                   int cam,
                                   const RigidTransform& X_WP);

/// Writes truth.csv, crossings.csv and ghosts.csv as images arrive; they appear only at Close().
class TruthWriter {
 public:
  /// Starts DIR/truth.csv, DIR/crossings.csv and DIR/ghosts.csv.
  explicit TruthWriter(const std::filesystem::path& dir);
  /// Appends image `image`'s truth: `crossings` per column, the probe at X_WP, and the ghosts
  /// expected per column (empty: none anywhere).
  void Append(const ImageEntry& image,
              const std::vector<std::vector<cloud::TruthCrossing>>& crossings,
              const std::vector<std::vector<cloud::GhostCrossing>>& ghosts,
              const Probe& probe,
              const RigidTransform& X_WP);
  /// Finishes the files. Throws Error naming a file that cannot be written.
  void Close();

 private:
  StagedFile truth_, crossings_, ghosts_;
};

/// Reads crossings.csv: for every image of `images`, per column, its crossings (row, flag, p_W,
/// n_W). Throws Error naming file:line for a malformed row, an unknown image or column.
std::vector<std::vector<std::vector<cloud::TruthCrossing>>> ReadCrossings(
    const std::filesystem::path& file, const std::vector<ImageEntry>& images);

/// Reads ghosts.csv: for every image of `images`, per column, its expected ghosts (row, p_W,
/// mirror_W, mirror_part, strength). Throws Error naming file:line for a malformed row, an unknown
/// image or column, a row outside the image or a negative strength.
std::vector<std::vector<std::vector<cloud::GhostCrossing>>> ReadGhosts(
    const std::filesystem::path& file, const std::vector<ImageEntry>& images);

}  // namespace povscan::dataset
