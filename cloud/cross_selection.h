#pragma once
// Cross-camera selection: the choice of a column's stripe among its candidates by what the other
// cameras see, where the choice by neighbouring columns (image_proc/stripe_quality.h) may have
// taken a ghost (the stripe mirrored in a shiny part) or stray light. Two facts decide:
// - A true surface point is seen by every camera that is not occluded there, where its
//   projection says. A mirror whose face crosses the laser plane shows every viewer the lit
//   point's virtual image in the plane, so such a ghost is confirmed too; any other mirror
//   shows it off the plane, where each camera's ray meets the plane at another point.
// - Along a laser ray only the first surface is lit, and a virtual image lies behind its mirror,
//   where the ray from the laser origin O has already crossed a surface: of two confirmed
//   candidates in one column (a column images nearly one laser ray) the one nearer O is the
//   surface. docs/robust.md gives the derivation and the measurements.

#include <vector>

#include "cloud/point_cloud.h"
#include "cloud/rejection.h"
#include "cloud/two_camera.h"
#include "core/probe.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// The candidates a column's choice passed over (RejectReason::kNotSelected), per column.
using PassedOver = std::vector<std::vector<image_proc::StripeSample>>;

/// Every candidate of one image per column: the chosen sample first (when valid), then the
/// passed-over ones.
using CandidateSets = std::vector<std::vector<image_proc::StripeSample>>;

/// The candidate sets of an image from its chosen profile and its passed-over candidates.
CandidateSets CandidateSetsOf(const image_proc::StripeProfile& chosen,
                              const PassedOver& passed_over);

/// True if a candidate of another camera of the frame (`frame`: one CandidateSets per camera)
/// confirms `sample` of camera `cam` in column u: the sample, triangulated and projected into
/// that camera, lies within params.tolerance_px of the candidate's row (interpolated between the
/// two columns around the projection where the candidate continues within continuity_px).
bool ConfirmedByOtherCameras(const Probe& probe,
                             const std::vector<CandidateSets>& frame,
                             int cam,
                             double u,
                             const image_proc::StripeSample& sample,
                             const TwoCameraParams& params);

/// One image's stripe as the robust reconstruction leaves it, for ReselectByOtherCameras to edit.
struct ImageStripe {
  int camera{0};                                ///< The probe camera that took it.
  const PassedOver* passed_over{nullptr};       ///< Its passed-over candidates.
  image_proc::StripeProfile* profile{nullptr};  ///< The chosen sample per column.
  PointCloud* points{nullptr};                  ///< The kept points (at most one per column).
  std::vector<double>* errors{nullptr};  ///< Per kept point against the truth; empty without it.
  RejectedPoints* rejected{nullptr};     ///< The rejected points, the passed-over ones among them.
};

/// In every column of `image` with a chosen sample and passed-over candidates: of the column's
/// candidates that another camera confirms (ConfirmedByOtherCameras against `frame`, the
/// frame's candidate sets as first chosen), the one nearest the laser origin O (the origin of P)
/// is kept. Where that is a passed-over one, it takes the chosen one's place: the sample, its
/// point and error move from the rejected to the kept ones, and the replaced point is rejected
/// with RejectReason::kTwoCamera. No candidate confirmed: nothing changes. Returns the columns
/// changed, in order.
std::vector<int> ReselectByOtherCameras(const Probe& probe,
                                        const std::vector<CandidateSets>& frame,
                                        const TwoCameraParams& params,
                                        const ImageStripe& image);

}  // namespace povscan::cloud
