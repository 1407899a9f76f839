#pragma once
// Synthetic stripe profiles of a flat surface, for tests of the checks that compare cameras.

#include <cmath>

#include "core/probe.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::test {

/// The row of camera `cam`'s column u at which the laser plane meets depth z (probe frame), by
/// bisection over the sensor's rows; NaN where the column does not reach z.
inline double RowAtDepth(const Probe& probe, int cam, int u, double z) {
  auto depth = [&](double v) {
    Eigen::Vector3d p;
    return probe.PixelToLaserPlane(cam, u, v, &p) ? p.z() - z : std::nan("");
  };
  double lo = 0, hi = probe.cameras[cam].height - 1.0;
  if (!(depth(lo) * depth(hi) <= 0)) return std::nan("");
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (depth(mid) * depth(lo) > 0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// The profile camera `cam` sees of a flat surface at depth z: in every column that reaches it,
/// the row of RowAtDepth with peak and quality `peak`.
inline image_proc::StripeProfile FlatProfile(const Probe& probe, int cam, double z, double peak) {
  image_proc::StripeProfile prof(probe.cameras[cam].width);
  for (int u = 0; u < static_cast<int>(prof.size()); ++u) {
    const double v = RowAtDepth(probe, cam, u, z);
    if (std::isfinite(v)) prof[u] = {v, true, peak, peak};
  }
  return prof;
}

}  // namespace povscan::test
