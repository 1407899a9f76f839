#pragma once
// The band of sensor rows the laser's light can reach in one frame, from the exact geometry: the
// part of every image outside it is black, so only the band needs rendering (docs/rendering.md).
//
// A pixel's value is albedo * power * cos(incidence) * min(1, r_min / r) * exp(-y_P^2 / 2 sigma^2)
// (povray_templates/probe.inc, materials.inc) at the surface point its ray meets, and a 16-bit
// image stores 0 below half a count, so light reaches only surface points within
// |y_P| <= LitHalfThicknessMm of the laser plane that O sees directly (the light casts shadows)
// inside the fan. Those points are sampled by rays from O across the fan and the sheet's
// thickness and projected into the camera; the band is their rows plus a margin for the sampling.
// It holds for the laser's direct light, whose every term (diffuse, highlight) carries the sheet's
// pattern (docs/materials.md): `albedo` is then the workpiece's PeakResponse (albedo + specular).
// Materials that mirror need the whole window (the caller falls back to it).

#include <array>
#include <optional>

#include "core/probe.h"
#include "core/ray_caster.h"

namespace povscan::scene_gen {

/// How densely the light's reach is sampled.
struct LightBandParams {
  int rays_per_column{4};  ///< Rays across the fan per sensor column.
  int thickness_rays{9};   ///< Rays across the sheet's lit thickness (odd: one in the plane).
  double margin_rows{3};   ///< Rows added on both sides for what falls between the rays.
};

/// Half the thickness of the sheet outside which its light is below half a 16-bit count on a
/// part of `albedo` (the most a part returns per unit of the sheet's pattern), mm (0 if the sheet
/// lights nothing at all).
double LitHalfThicknessMm(const Probe& probe, double albedo);

/// Rows [first, last] of camera `cam` that light can reach with the probe at X_WP (in the frame of
/// `truth`'s workpiece), or nullopt if the light meets no surface in front of the camera.
std::optional<std::array<int, 2>> LitRowBand(const Probe& probe,
                                             int cam,
                                             const RigidTransform& X_WP,
                                             const RayCaster& truth,
                                             double albedo,
                                             const LightBandParams& params = {});

}  // namespace povscan::scene_gen
