#pragma once
// The laser-shadow check: along a ray of the laser sheet only the first surface is lit, so a
// stripe point that lies behind a surface the probe has measured, along its own laser ray, was
// not lit by the sheet: it is a ghost (a virtual image behind a mirror) or stray light. The
// measured surface must be one both cameras confirm (CrossCheck's kAgrees): a point that only
// one camera sees may itself be a ghost floating in front of the true surface. Everything is in
// the laser plane of one frame, in polar coordinates about the laser origin O (the origin of P).

#include <vector>

#include "cloud/two_camera.h"
#include "core/probe.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// For every camera of one frame (`profiles` and their `verdicts` from CrossCheck, one per
/// camera), per column: true where the sample lies more than params.shadow_margin_mm behind a
/// confirmed surface along its laser ray. The confirmed surface is the polyline of each camera's
/// confirmed samples in neighbouring columns whose rows differ by at most params.continuity_px,
/// its range interpolated at the sample's laser angle. All false when shadow_margin_mm is 0.
std::vector<std::vector<bool>> LaserShadowed(const Probe& probe,
                                             const std::vector<image_proc::StripeProfile>& profiles,
                                             const std::vector<std::vector<CrossVerdict>>& verdicts,
                                             const TwoCameraParams& params);

}  // namespace povscan::cloud
