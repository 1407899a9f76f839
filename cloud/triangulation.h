#pragma once
// Pixel -> camera ray -> laser plane -> probe frame -> world frame.

#include <optional>

#include "cloud/point_cloud.h"
#include "core/probe.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// Triangulates the stripe sample at pixel (u, v) of camera `cam`: the camera ray meets the laser
/// plane y_P = 0. Returns p_PQ (probe frame) or nullopt if the ray misses the plane or the point
/// lies outside the probe's measuring range [near_mm, far_mm].
std::optional<Eigen::Vector3d> TriangulatePixel(const Probe& probe, int cam, double u, double v);

/// The world point of sample `s` at column `u` of camera `cam` (p_W = X_WP p_P), with its pixel,
/// frame, intensity and view direction; nullopt where TriangulatePixel gives none.
std::optional<CloudPoint> MakePoint(const Probe& probe,
                                    int cam,
                                    const RigidTransform& X_WP,
                                    uint32_t frame,
                                    int u,
                                    const image_proc::StripeSample& s);

/// Triangulates every valid sample of a stripe profile and appends world points (p_W = X_WP p_P).
/// Returns how many points were added.
int AddProfile(const Probe& probe,
               int cam,
               const RigidTransform& X_WP,
               uint32_t frame,
               const image_proc::StripeProfile& profile,
               PointCloud* cloud);

}  // namespace povscan::cloud
