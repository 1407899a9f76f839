#pragma once
// Two-camera consistency: both cameras of the probe image the same laser line. A stripe sample of
// one camera triangulates to a point of the laser plane; projected into the other camera it falls
// on a column and a row. Where the other camera sees a stripe in that column (it is not occluded
// there), its row must agree within a tolerance; a sample the other camera contradicts is
// rejected. Where it keeps no stripe there, the light its checks rejected in that column may
// contradict the sample instead (docs/robust.md). The geometry is the probe's alone (the probe
// frame), so no pose is involved.

#include <vector>

#include "core/probe.h"
#include "core/yaml_reader.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// Parameters of the two-camera check; docs/robust.md justifies the default.
struct TwoCameraParams {
  bool enabled{true};  ///< Run the check (needs two or more cameras).
  /// The largest disagreement, in the other camera's pixels, between where a point projects and
  /// the row that camera extracted. 1 px: five times the disagreement two Gaussian-fit estimates
  /// of the industrial_cmos preset show at their 99th percentile (0.2 px each, docs/validation.md).
  double tolerance_px{1.0};
  /// The other camera's stripe is interpolated between the two columns around the projection
  /// when their rows differ by at most this (px); else the nearer column's row is used.
  double continuity_px{2.0};
  /// A contradicted sample is kept when its peak is at least this many times the other camera's
  /// stripe there: a Lambertian surface sends both cameras the same radiance and the sheet's
  /// centre gives the brightest line, so of two contradicting stripes the clearly dimmer one is
  /// the stray light (the sheet's tail on a face it grazes, a reflection, a blur). 1.25: 3.5 times
  /// the 7 % spread that 5 % speckle in each camera gives the ratio of two true stripes' peaks.
  double keep_brighter_ratio{1.25};
  /// Cross-camera selection (cloud/cross_selection.h): of a column's candidates that another
  /// camera confirms, the one nearest the laser origin is kept, before the contradiction check.
  bool reselect{true};
  /// The laser-shadow check (cloud/laser_shadow.h): a point farther than this (mm) behind a
  /// surface both cameras confirm, along its laser ray, is rejected; 0 turns it off. 1 mm: 30
  /// times the noise of a confirmed point's range (0.03 mm RMS through industrial_cmos), and
  /// twice the outlier threshold, so that no point within the threshold of a surface is lost.
  double shadow_margin_mm{1.0};
};

/// Loads `two_camera:` parameters from YAML (unknown keys are errors).
TwoCameraParams LoadTwoCameraParams(const YamlNode& node);

/// What the other camera says about one sample.
enum class CrossVerdict {
  kNoEvidence,    ///< Not triangulated, outside the other sensor, or no stripe there.
  kAgrees,        ///< Within the tolerance.
  kContradicted,  ///< The other camera's stripe (or rejected light) lies farther than it.
};

/// The verdict on every column of `profiles[cam]` from every other camera of the frame (one
/// profile per camera, the same frame): kContradicted if any other camera contradicts it (sees
/// the line at another row, with a peak above 1 / keep_brighter_ratio of this one's), else
/// kAgrees if any agrees.
std::vector<CrossVerdict> CrossCheck(const Probe& probe,
                                     const std::vector<image_proc::StripeProfile>& profiles,
                                     int cam,
                                     const TwoCameraParams& params);

/// Light a camera saw in a column but did not keep: a candidate its quality checks or its choice
/// rejected.
struct RejectedSample {
  double v{0};              ///< Subpixel row.
  double peak{0};           ///< Peak intensity (full scale 1).
  bool may_outweigh{true};  ///< False for light too faint to trust (kContrast): it only agrees.
};

/// Per column of one camera's image, the light it saw there but did not keep.
using RejectedLight = std::vector<std::vector<RejectedSample>>;

/// As above, with `rejected` (one per camera, or empty: none known). Where another camera keeps
/// no stripe in the column nearest the projection, the light it rejected there judges instead:
/// the sample is contradicted if none of it lies within the tolerance and some of the light that
/// may outweigh is brighter than keep_brighter_ratio times the sample (weaker evidence than a kept
/// stripe: the sample must be the clearly dimmer). Both cameras see stray light off the sheet (the
/// sheet's tail on a face beyond an edge), at rows that triangulate to different points.
std::vector<CrossVerdict> CrossCheck(const Probe& probe,
                                     const std::vector<image_proc::StripeProfile>& profiles,
                                     const std::vector<RejectedLight>& rejected,
                                     int cam,
                                     const TwoCameraParams& params);

}  // namespace povscan::cloud
