#pragma once
// The free-space check across frames: a laser frame's sheet lights the first surface along each of
// its rays, so the space between the laser origin and the stripe it measured is empty. A point of
// another frame that lies in that space contradicts the stripe; where two parallel sheets on either
// side of the point both say so (in front of their stripes, or of every sample about a depth jump
// in them), the lone point is the one taken to be wrong (stray light, a ghost). The same holds the
// other way round: a point behind a level surface that the sheets on both sides of it see, along
// rays that run along its own, could only have been lit through that surface (occluded; a side that
// slopes towards the point, as a concave crease's, does not judge). This is the visibility
// constraint of depth-map fusion (Merrell et al., "Real-time visibility-based fusion of depth
// maps", ICCV 2007, s. 4.2: a "free-space violation", and the occlusion that is its converse), with
// the laser sheet as the depth map. It needs views of one place from other frames: in a scan's
// stream, the neighbouring frames of a pass and of the pass before (StreamFrames); on the adaptive
// strategy's merged passes, every frame.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan::cloud {

/// `robust: free_space:` in a scene file; docs/robust.md justifies the defaults.
struct FreeSpaceParams {
  /// Run the check: in every scan's stream (each frame against its pass's neighbours, rejection
  /// reason free_space) and on the adaptive strategy's merged cloud.
  bool enabled{true};
  /// Two parallel sheets at most this far apart (mm) on either side of a point judge it
  /// together. Twice the 0.57 mm profile spacing the coverage tolerance allows, so that the
  /// frames either side of a point's own bracket it; a surface narrower than this between them
  /// (a ridge, a slot) is what the check can mistake. (0, 10].
  double bracket_mm{1.2};
  /// A point is in a sheet's free space when it lies this far (mm) in front of the stripe along
  /// the sheet's laser ray, occluded when this far behind: below the 0.5 mm outlier threshold,
  /// ten times the sensor's noise.
  double margin_mm{0.3};
  /// The two samples about a point's laser angle judge only when they lie this close (mm)
  /// across, else it is a gap. When they lie this close in range too, and the samples within
  /// this distance across of its ray lie this close to their least-squares line (a continuous
  /// surface of any slope), the stripe is interpolated between the two; else it is a depth jump
  /// (or a face grazed along its rays): only a point in front of all of them is in front, only
  /// one behind all of them behind. (0, 2].
  double continuity_mm{0.5};
  /// A point is rejected when at least this many votes contradict it: bracketing pairs, and one
  /// per direction of sheets that finds it occluded.
  int min_votes{1};
};

/// Loads `free_space:` parameters (a bare `free_space: false` turns it off; unknown keys are
/// errors).
FreeSpaceParams LoadFreeSpaceParams(const YamlNode& node);

/// For each point of `cloud`, the pairs of other frames whose parallel sheets bracket it and
/// both of whose stripes it lies in front of, with no parallel sheet between them it does not
/// (FreeSpaceParams), plus one for each direction of parallel sheets that finds it occluded.
/// `X_WP[frame]` is each frame's probe pose in the cloud's frame; the sheet is
/// `laser_plane_P` (Probe::laser_plane_P), its rays from P's origin projected onto it. At most
/// the 64 nearest sheets judge a point. Throws Error for a point whose frame has no pose, or a
/// laser plane that contains no ray along z_P.
std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params);

/// As above, judging only the points [first, first + count) of `cloud`; every point judges.
std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params,
                                size_t first,
                                size_t count);

/// A scan's stream judges a frame's points by the frames of its own pass at most this many
/// frames before or after it, and by at most this many of the pass before: the frames held back,
/// and the work per frame, are bounded.
constexpr int kStreamFrames = 16;

/// The most memory (bytes) the points of a pass may take for the pass after it to be judged by
/// them: a longer pass, predicted from its frames before any is rendered, judges only itself.
constexpr double kStreamPassBytes = 256e6;

/// The frames that judge a frame's points as a scan streams, and the latest of them.
struct StreamJudges {
  std::vector<uint32_t> frames;  ///< Ascending, without the frame itself.
  uint32_t last{0};              ///< The latest judge, or the frame: it is judged once that is in.
};

/// A scan's frames as its stream's free-space check sees them, prepared once in O(frames log
/// frames): each frame's sheet (laser_plane_P at X_WP[j]) and its pass, a run of equal `pass`
/// values. Frames not `usable` (a failed pose) judge nothing.
class StreamFrames {
 public:
  /// `points_per_frame` bounds a frame's points (cameras x sensor columns): with it the memory
  /// the pass before takes is predicted (kStreamPassBytes).
  StreamFrames(const std::vector<RigidTransform>& X_WP,
               const std::vector<int>& pass,
               const std::vector<bool>& usable,
               const Eigen::Hyperplane<double, 3>& laser_plane_P,
               const FreeSpaceParams& params,
               size_t points_per_frame);

  /// The judges of frame k's points `points_k`: the usable frames whose sheets pass within
  /// bracket_mm of one of them, among
  ///  - the frames of k's own pass within kStreamFrames of k, before and after it, and
  ///  - the kStreamFrames nearest the points of the pass just before (complete when k is in), if
  ///    its sheets are parallel (a raster's) and its points fit kStreamPassBytes.
  StreamJudges JudgesOf(const PointCloud& points_k, uint32_t k) const;

  /// The earliest frame that JudgesOf may name for frame k or any later frame: a stream keeps
  /// the points of the frames from there on.
  uint32_t Earliest(uint32_t k) const { return earliest_.at(k); }

 private:
  bool Near(const Eigen::Hyperplane<double, 3>& sheet, const PointCloud& points) const;
  void BeforeOf(const PointCloud& points_k, uint32_t k, std::vector<uint32_t>* out) const;

  FreeSpaceParams params_;
  std::vector<Eigen::Hyperplane<double, 3>> sheet_;  // per frame, in the cloud's frame
  std::vector<bool> usable_;
  std::vector<uint32_t> run_start_;  // per frame: the first frame of its run
  std::vector<uint32_t> run_end_;    // per frame: one past the last frame of its run
  // Per run start, when the run may judge the next one: its frames by their sheets' offset
  // along its first sheet's normal.
  std::vector<std::vector<std::pair<double, uint32_t>>> by_offset_;
  std::vector<uint32_t> earliest_;
};

/// What RejectInFreeSpace removed, judged against the truth where it was given.
struct FreeSpaceStats {
  bool ran{false};     ///< The check ran (enabled, and there were points).
  size_t checked{0};   ///< Points checked.
  size_t rejected{0};  ///< Points removed.
  bool judged{false};  ///< Errors against the truth were given.
  size_t right{0};     ///< Removed points that are outliers (IsOutlier at the threshold).
  size_t outliers{0};  ///< Outliers among the checked points.
  /// right / rejected: the share of removals that removed an outlier; NaN if none.
  double Precision() const;
  /// right / outliers: the share of the outliers removed; NaN if there were none.
  double Recall() const;
};

/// Removes from `cloud` its points with at least params.min_votes FreeSpaceVotes, appending them
/// to `rejected` (if not null). `errors` (one per point against the truth, NaN: no surface; or
/// empty) judges each at `threshold` mm. Does nothing when params.enabled is false.
FreeSpaceStats RejectInFreeSpace(const std::vector<RigidTransform>& X_WP,
                                 const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                 const FreeSpaceParams& params,
                                 const std::vector<double>& errors,
                                 double threshold,
                                 PointCloud* cloud,
                                 PointCloud* rejected);

}  // namespace povscan::cloud
