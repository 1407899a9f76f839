#pragma once
// Ground truth from the exact geometry: the true surface point behind every reconstructed point,
// and the true stripe position in every sensor column of every image.

#include <vector>

#include "cloud/ghost_truth.h"
#include "cloud/point_cloud.h"
#include "core/probe.h"
#include "core/ray_caster.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// Error statistics of a set of point errors, mm.
struct ErrorStats {
  size_t points{0};      ///< Points compared.
  size_t no_surface{0};  ///< Points whose camera ray meets no true surface (counted as outliers).
  double rms_mm{0};      ///< Root mean square error.
  double mean_mm{0};     ///< Mean signed error along the camera ray (+ = behind the surface).
  double p95_mm{0};      ///< 95th percentile of |error|.
  double max_mm{0};      ///< Largest |error|.
  size_t outliers{0};    ///< |error| > outlier_threshold_mm, plus no_surface.
  double outlier_threshold_mm{0.5};
};

/// The error of each point: the ray from the camera centre through the point's pixel (column,
/// row), placed by the TRUE pose `frame_poses[frame]`, is cast into the true geometry; the error
/// is the distance from the point to that hit, signed + when the point lies behind the surface.
/// NaN when the ray meets no surface. Points triangulated with another pose (latched) thereby
/// carry their registration error.
std::vector<double> PointErrors(const PointCloud& cloud,
                                const Probe& probe,
                                const std::vector<RigidTransform>& frame_poses,
                                const RayCaster& truth);

/// AtDepthEdges' default depth jump between neighbouring pixel rays (mm): twice the outlier
/// threshold, so that a jump smaller than an outlier's error is no edge.
constexpr double kDepthEdgeJumpMm = 1.0;

/// For each point, whether it lies at a depth edge of the true surface: the rays through the
/// eight pixels one step from its own (column and row +-1, placed by the TRUE pose) meet the
/// true surface more than `jump_mm` along the ray from where its own ray does, or meet nothing.
/// There a sub-pixel error can carry the measurement across the edge, and its error against the
/// truth (PointErrors, along the ray) measures the edge more than the scanner. A point whose own
/// ray meets nothing is not at an edge (it stays an outlier, ErrorStats::no_surface).
std::vector<bool> AtDepthEdges(const PointCloud& cloud,
                               const Probe& probe,
                               const std::vector<RigidTransform>& frame_poses,
                               const RayCaster& truth,
                               double jump_mm = kDepthEdgeJumpMm);

/// RMS, p95, max and outlier count of `errors` (NaN = no surface, counted as an outlier).
ErrorStats SummarizeErrors(const std::vector<double>& errors, double outlier_threshold_mm = 0.5);

/// Why a true stripe sample is or is not measurable (checked in this order).
enum class TruthFlag {
  kValid,           ///< Lit by the laser, seen by the camera, inside the range and the fan.
  kOutOfRange,      ///< Outside [near, far] or outside the laser fan.
  kCameraOccluded,  ///< Something lies between the camera and the point.
  kLaserShadowed,   ///< Something lies between the laser origin O and the point.
  kGrazing,         ///< The laser meets the surface past the grazing limit.
};

/// A short name for reports: valid, out_of_range, camera_occluded, laser_shadowed, grazing.
const char* TruthFlagName(TruthFlag flag);

/// One true crossing of the laser plane in a sensor column.
struct TruthCrossing {
  double v{0};  ///< Subpixel row.
  TruthFlag flag{TruthFlag::kValid};
  Eigen::Vector3d p_W;   ///< The surface point.
  double irradiance{0};  ///< Expected stripe peak relative to the laser's peak_irradiance.
  Eigen::Vector3d n_W{Eigen::Vector3d::Zero()};  ///< The unit outward surface normal there.
};

/// The true stripe of one image. The laser-plane points that sensor column u can image form a line
/// L_u (the column's plane of rays meets the laser plane); every place where L_u meets the
/// workpiece surface is a candidate stripe point, found by exact ray casting along L_u. With lens
/// distortion L_u is the curve of laser-plane points of pixels (u, v), followed in chords and each
/// hit moved onto the curve. Each gets its exact subpixel row (its distorted projection) and a
/// flag. Faces shared inside the union are skipped.
std::vector<std::vector<TruthCrossing>> TrueStripe(const Probe& probe,
                                                   int cam,
                                                   const RigidTransform& X_WP,
                                                   const RayCaster& truth,
                                                   int first_row,
                                                   int last_row,
                                                   double grazing_deg = 85);

/// Stripe-level comparison of an extracted profile with the truth.
struct StripeComparison {
  size_t truth_valid{0};  ///< Columns with a valid true crossing.
  size_t truth_unmeasurable{
      0};                      ///< Columns whose only crossings are occluded/out of range/grazing.
  size_t by_flag[5]{};         ///< Crossings counted by TruthFlag (index = enum value).
  size_t detected{0};          ///< Columns where the extractor reported a stripe.
  size_t matched{0};           ///< Detections within match_px of a valid crossing.
  size_t false_detections{0};  ///< Detections where the truth has no valid crossing.
  size_t wrong{0};             ///< Detections farther than match_px from every valid crossing.
  size_t missed{0};            ///< Valid crossings with no detection.
  size_t ghost_columns{0};     ///< Columns where a ghost is expected (ExpectedGhosts).
  /// False or wrong detections within match_px of an expected ghost: the camera took the
  /// stripe's mirror image.
  size_t ghost_detections{0};
  double sum_err_px{0};  ///< Sum and sum of squares of (detected - true) v over matches.
  double sum_sq_err_px{0};
  /// Adds another comparison's counts.
  void Add(const StripeComparison& o);
  double RmsPx() const;   ///< RMS stripe error over matches, px.
  double BiasPx() const;  ///< Mean stripe error over matches, px.
};

/// Compares `profile` with `truth` column by column; with `ghosts` (ExpectedGhosts of the same
/// image) the detections that are not matched are also checked against the expected ghosts.
StripeComparison CompareStripe(const image_proc::StripeProfile& profile,
                               const std::vector<std::vector<TruthCrossing>>& truth,
                               double match_px = 2.0,
                               const std::vector<std::vector<GhostCrossing>>* ghosts = nullptr);

}  // namespace povscan::cloud
