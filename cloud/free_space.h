#pragma once
// The free-space check across frames: a laser frame's sheet lights the first surface along each
// of its rays, so the space between the laser origin and the stripe it measured is empty. A
// point of another frame that lies in that space contradicts the stripe; where two parallel
// sheets on either side of the point both say so, over continuous stretches of their stripes,
// the lone point is the one taken to be wrong (stray light, a ghost). This is the visibility
// constraint of depth-map fusion (Merrell et al., "Real-time visibility-based fusion of depth
// maps", ICCV 2007, s. 4.2: a "free-space violation"), with the laser sheet as the depth map. It
// needs views of one place from other frames: the adaptive strategy's merged passes.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan::cloud {

/// `robust: free_space:` in a scene file; docs/robust.md justifies the defaults.
struct FreeSpaceParams {
  bool enabled{true};  ///< Run the check on the adaptive strategy's merged cloud.
  /// Two parallel sheets at most this far apart (mm) on either side of a point judge it
  /// together. Twice the 0.57 mm profile spacing the coverage tolerance allows, so that the
  /// frames either side of a point's own bracket it; a surface narrower than this between them
  /// (a ridge, a slot) is what the check can mistake. (0, 10].
  double bracket_mm{1.2};
  /// A point is in a sheet's free space when it lies this far (mm) in front of the stripe along
  /// the sheet's laser ray: below the 0.5 mm outlier threshold, ten times the sensor's noise.
  double margin_mm{0.3};
  /// The stripe is interpolated between two neighbouring samples (in laser angle) only when they
  /// lie this close (mm) across and in range: a continuous stretch, not a gap or a depth jump.
  /// (0, 2].
  double continuity_mm{0.5};
  /// A point is rejected when at least this many bracketing pairs contradict it.
  int min_votes{1};
};

/// Loads `free_space:` parameters (a bare `free_space: false` turns it off; unknown keys are
/// errors).
FreeSpaceParams LoadFreeSpaceParams(const YamlNode& node);

/// For each point of `cloud`, the pairs of other frames whose parallel sheets bracket it and
/// both of whose stripes it lies in front of, with no parallel sheet between them it does not
/// (FreeSpaceParams). `X_WP[frame]` is each frame's probe pose in the cloud's frame; the sheet is
/// `laser_plane_P` (Probe::laser_plane_P), its rays from P's origin projected onto it. At most
/// the 64 nearest sheets judge a point. Throws Error for a point whose frame has no pose, or a
/// laser plane that contains no ray along z_P.
std::vector<int> FreeSpaceVotes(const PointCloud& cloud,
                                const std::vector<RigidTransform>& X_WP,
                                const Eigen::Hyperplane<double, 3>& laser_plane_P,
                                const FreeSpaceParams& params);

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
