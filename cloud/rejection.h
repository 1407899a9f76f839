#pragma once
// The robust reconstruction's settings (`robust:` in a scene file) and its accounting: every
// rejected point counted by reason and, with the ground truth, judged: a true outlier removed or
// a good point lost, from which the filter's precision and recall follow.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "cloud/free_space.h"
#include "cloud/point_cloud.h"
#include "cloud/two_camera.h"
#include "core/yaml_reader.h"
#include "image_proc/stripe_quality.h"

namespace povscan::cloud {

/// `robust:` in a scene file: the quality checks, the candidate selection and the two-camera
/// check, on by default (docs/robust.md).
struct RobustParams {
  bool enabled{true};  ///< false: one stripe per column as the extractor finds it.
  image_proc::StripeQualityParams quality;  ///< `quality:` the per-candidate checks and selection.
  TwoCameraParams two_camera;               ///< `two_camera:` the consistency of both cameras.
  /// `free_space:` the check across frames: in the stream, and on the adaptive strategy's merged
  /// passes.
  FreeSpaceParams free_space;
  bool write_rejected{true};  ///< Write DIR/rejected.ply (points with a reason).
};

/// Loads `robust:` ({ enabled, quality: {...}, two_camera: {...}, free_space: {...},
/// write_rejected }); a bare `robust: false` turns it off. Unknown keys are errors.
RobustParams LoadRobustParams(const YamlNode& node);

/// Points the robust reconstruction rejected, each with its reason and error.
struct RejectedPoints {
  PointCloud points;             ///< Triangulated as if kept.
  std::vector<uint8_t> reasons;  ///< image_proc::RejectReason of each.
  std::vector<double> errors;    ///< Against the truth (mm, NaN: no surface); empty without it.
  /// Appends one point.
  void Add(const CloudPoint& p, image_proc::RejectReason reason) {
    points.push_back(p);
    reasons.push_back(static_cast<uint8_t>(reason));
  }
};

/// Rejections by reason, judged against the truth.
struct RejectionStats {
  /// Rejected points by image_proc::RejectReason (index kKept unused).
  size_t rejected[image_proc::kRejectReasons]{};
  /// Of those, true outliers (|error| above the threshold, or no true surface on the ray).
  size_t right[image_proc::kRejectReasons]{};
  size_t judged{0};         ///< Rejected points judged against the truth.
  size_t kept{0};           ///< Kept points judged.
  size_t kept_outliers{0};  ///< Kept points that are outliers.
  /// Columns where the other camera chose the stripe among the candidates (cross_selection.h).
  size_t reselected{0};
  /// Counts a rejected point; `error` NaN = no true surface; `judged` false: no truth.
  void AddRejected(image_proc::RejectReason reason, double error, bool judged, double threshold);
  /// Counts a kept point against the truth.
  void AddKept(double error, double threshold);
  /// Adds another's counts.
  void Add(const RejectionStats& other);
  /// All rejected points.
  size_t Rejected() const;
  /// All rejected true outliers.
  size_t Right() const;
  /// Right / rejected (judged): the share of rejections that removed an outlier; NaN if none.
  double Precision() const;
  /// Right / (right + kept outliers): the share of outliers removed; NaN if there were none.
  double Recall() const;
};

/// True when `error` (mm, NaN: no true surface) makes a point an outlier at `threshold`.
bool IsOutlier(double error, double threshold);

}  // namespace povscan::cloud
