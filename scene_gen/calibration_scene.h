#pragma once
// Calibration frames: a target plate (core/calibration_target.h) seen by one probe camera, either
// under a flood light with the laser off (the pattern, for intrinsics, poses and hand-eye) or
// under the laser alone on the plate's plain face (the stripe, for the laser plane).

#include <string>

#include "core/calibration_target.h"
#include "core/probe.h"

namespace povscan::scene_gen {

/// Which light a calibration frame is taken under.
enum class CalibrationLight {
  kFlood,  ///< A point light at the laser origin O, laser off: the printed pattern.
  kLaser,  ///< The laser sheet alone; the plate shows its plain light face (no pattern).
};

/// The text of one calibration frame's .pov: camera `cam` of `probe` at X_WP looking at `target`.
/// `flood_irradiance` is the flood light's intensity (image value of a white normal surface).
/// A distorted camera includes its lens include, as FrameScene does.
std::string CalibrationScene(const Probe& probe,
                             int cam,
                             const RigidTransform& X_WP,
                             const CalibrationTarget& target,
                             CalibrationLight light,
                             double flood_irradiance = 0.9);

}  // namespace povscan::scene_gen
