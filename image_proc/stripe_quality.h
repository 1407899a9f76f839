#pragma once
// Robust stripe extraction: several stripe candidates per sensor column, each judged by quality
// checks (flank, width, symmetry, contrast against the background noise, saturation), and the
// selection of one candidate per column by its consistency with the neighbouring columns, with a
// check of the columns where a stripe segment ends. Every rejected candidate keeps its reason.
// docs/robust.md derives each check's default from the sensor and the laser sheet.

#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "core/yaml_reader.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::image_proc {

/// Why a stripe candidate or point was rejected (kKept: it was not).
enum class RejectReason : uint8_t {
  kKept,         ///< Not rejected.
  kFlank,        ///< A neighbour of the peak pixel drops to the background: cut by an edge.
  kContrast,     ///< The peak is too few noise sigmas above the background.
  kWidth,        ///< Narrower or wider than any image of the laser sheet.
  kSymmetry,     ///< The half widths on the two sides differ: truncated or two stripes merged.
  kSaturation,   ///< Samples at the peak reach the sensor's full scale: the fit is biased.
  kNotSelected,  ///< Another candidate in the column fits the neighbouring columns better.
  kSegmentEnd,   ///< The last column of a segment lit over less than half its width.
  kTwoCamera,    ///< The other camera sees the same laser line elsewhere (cloud/two_camera.h).
  kLaserShadow,  ///< Behind a surface both cameras confirm, along its laser ray (laser_shadow.h).
  kShoulder,     ///< Light beside the peak above the stripe's own Gaussian: other light merged in.
  kFreeSpace,    ///< In front of, or occluded behind, neighbouring frames' stripes (free_space.h).
  /// Far narrower than the sheet's image on a surface square to the probe: seen at grazing, or
  /// cut by an edge, where a row of stripe error moves the point far along its ray.
  kForeshortened,
};

/// The number of RejectReason values.
constexpr int kRejectReasons = 13;

/// The reasons' report names: kept, flank, contrast, width, symmetry, saturation, not_selected,
/// segment_end, two_camera, laser_shadow, shoulder, free_space, foreshortened.
const char* RejectReasonName(RejectReason reason);

/// The parameters of the quality checks and the selection; docs/robust.md justifies the defaults.
struct StripeQualityParams {
  /// Contrast: the peak must stand this many background-noise sigmas above the background (the
  /// noise from the median absolute deviation of the column's background samples). 6 sigma: a
  /// Gaussian false alarm below 1e-9 per sample.
  double min_snr{6};
  /// Width: the stripe's sigma (FWHM / 2.355) must lie in [min_sigma_px, max_sigma_px]. A sheet of
  /// sigma 0.2 mm is 1.2 px at the default probe's far limit, 2.5 px at its near limit on a
  /// surface square to the probe, wider on one tilted towards the camera. A
  /// one-pixel event (hot pixel, noise spike) measures a FWHM of at most 1 px, sigma <= 0.425:
  /// 0.5 refuses it; 8 px is twice a 4 px sheet image (a surface tilted towards the camera at the
  /// near limit).
  double min_sigma_px{0.5};
  double max_sigma_px{8};  ///< See min_sigma_px.
  /// Symmetry: |R - L| / (R + L) of the half widths at half maximum on either side of the peak.
  /// 0.15: five times the spread 5 % speckle gives a clean stripe's asymmetry (docs/robust.md).
  double max_asymmetry{0.15};
  /// Saturation: a sample at or above this fraction of full scale is clipped. A clipped
  /// candidate's row is its half-maximum midpoint (half_centre_px), not the method's fit, whose
  /// premise (the peak's shape) the clipping broke (docs/robust.md)...
  double saturation_level{0.999};
  /// ...and a candidate with more clipped samples at its peak than this fails. 8: the widest
  /// sheet image (sigma 4 px at the near limit, above) clips 8 samples at 1.65 x full scale; a
  /// wider plateau is a glint far brighter than the stripe, or wider than it.
  int max_saturated_px{8};
  /// Candidates per column: the brightest local maxima at least 2 window_px apart.
  int max_candidates{3};
  /// Selection: a candidate continues a neighbouring column's stripe when their rows differ by
  /// at most this (px); the one with the most continuing neighbours is chosen.
  double continuity_px{2};
  /// Segment end: a stripe with a continuing neighbour on one side only whose peak is below this
  /// fraction of that neighbour's is lit over less than half the pixel (area sampling): its pixel
  /// centre is off the lit surface.
  double min_end_ratio{0.5};
  /// Shoulder: no sample from max(2, 2 sigma) to max(3, 3 sigma) rows off the peak may exceed
  /// the Gaussian of the stripe's own FWHM and half-maximum centre by more than this fraction of
  /// the peak, nor by 4 noise sigmas. There a clean stripe is below 14 % of its peak; light above
  /// it is another surface's, beside a stripe an edge has cut: its centre is off (docs/robust.md).
  /// A side where the light rises again by as much (a resolved second maximum: a ghost beside the
  /// stripe) does not count. 0 turns it off.
  double max_shoulder{0.1};
  /// Foreshortening: a stripe whose sigma, less the image's blur, is narrower than the sheet's
  /// image on a surface square to the probe at its pixel by more than this factor fails. The
  /// factor is what one row of stripe error costs along the camera ray against that surface
  /// (cloud::FaceOnStripeSigma). 2: on the paper's probe the camera then meets a surface tilted
  /// about the laser line at 71-78 degrees across the range, the camera on the sheet's other side
  /// at 8-50, for a stripe whose width is measured exactly (a narrow one's varies with its phase:
  /// docs/robust.md). 0 turns it off; it needs a StripeWidthReference.
  double max_foreshortening{2};
};

/// What the foreshortening check compares a stripe's width with.
struct StripeWidthReference {
  /// The image's size, CV_32FC1: per pixel the sigma (px) of the sheet's image on a surface
  /// square to the probe (cloud::FaceOnStripeSigmaImage); NaN: not judged.
  cv::Mat face_on_sigma_px;
  /// The sigma (px) of the blur the image adds to every stripe (the sensor's PSF), taken out of
  /// the measured sigma in quadrature.
  double blur_px{0};
};

/// Loads `quality:` parameters from YAML (unknown keys are errors).
StripeQualityParams LoadStripeQualityParams(const YamlNode& node);

/// What the checks measure of one candidate.
struct StripeMeasures {
  double background{0};  ///< The column's background level.
  double noise{0};       ///< The background noise sigma (0 on a noise-free image).
  double snr{0};         ///< (peak - background) / noise (infinite when noise is 0).
  double sigma_px{0};    ///< FWHM / 2.355 (0 when a half maximum is not crossed in the window).
  double asymmetry{0};   ///< |R - L| / (R + L) of the half widths at half maximum.
  int saturated{0};      ///< Clipped samples in the peak's run.
  /// The largest excess of the samples 2-3 sigma off the peak over the stripe's own Gaussian
  /// (height, half_centre_px, sigma_px), as a fraction of the height (0 without a width or when
  /// clipped).
  double shoulder{0};
  /// The midpoint of the two half-maximum crossings (NaN when one is not crossed): the centre of
  /// a symmetric profile whatever its top, clipped or not (a clipped candidate's row).
  double half_centre_px{std::numeric_limits<double>::quiet_NaN()};
  /// The face-on sigma over the stripe's own sigma less the blur (StripeWidthReference; infinite
  /// when the stripe is no wider than the blur, 0 when not measured).
  double foreshortening{0};
};

/// One stripe candidate of a column.
struct StripeCandidate {
  StripeSample sample;                       ///< Row and peak; valid if the method found it.
  StripeMeasures measures;                   ///< What the checks measured.
  RejectReason reason{RejectReason::kKept};  ///< The first check it failed (kKept: none).
};

/// The candidates of every sensor column, brightest first.
using CandidateImage = std::vector<std::vector<StripeCandidate>>;

/// Measures a candidate whose peak is sample `k` of `line` (n samples) against `background`
/// and `noise`; samples >= q.saturation_level count as clipped.
StripeMeasures MeasureStripe(
    const float* line, int n, int k, double background, double noise, const StripeQualityParams& q);

/// The first check that `m` fails, in the order saturation, contrast, width, symmetry, shoulder,
/// foreshortening (kKept: none).
RejectReason JudgeStripe(const StripeMeasures& m, const StripeQualityParams& q);

/// Up to q.max_candidates candidates in every column of `image` (CV_32FC1) within rows
/// [first_row, last_row], each located by params.method (a plug-in: its one row per column)
/// and judged by JudgeStripe; the existing flank test's refusals become kFlank. With `width`
/// (the image's size), each candidate's foreshortening is measured at its pixel.
CandidateImage ExtractCandidates(const cv::Mat& image,
                                 const ExtractorParams& params,
                                 const StripeQualityParams& q,
                                 int first_row = 0,
                                 int last_row = -1,
                                 const std::string& image_name = "",
                                 const StripeWidthReference* width = nullptr);

/// Picks at most one candidate per column: among those that passed, the one continuing most
/// neighbouring columns (within two columns, rows within q.continuity_px; ties: the brighter),
/// then rejects segment ends (RejectReason::kSegmentEnd). The others get kNotSelected. Returns
/// the profile; `candidates` keeps every decision.
StripeProfile SelectCandidates(CandidateImage* candidates, const StripeQualityParams& q);

/// Per column, the samples of the candidates SelectCandidates passed over (kNotSelected) that
/// its checks would have kept had it chosen them (not a dim segment end): the alternatives that
/// a later step may take instead (cloud/cross_selection.h).
std::vector<std::vector<StripeSample>> PassedOverCandidates(const CandidateImage& candidates,
                                                            const StripeQualityParams& q);

}  // namespace povscan::image_proc
