#pragma once
// Scene plus pose -> POV-Ray scene text. The workpiece goes into one include shared by all
// frames; each (frame, camera) gets a small .pov that places the camera and the laser.

#include <string>

#include "core/probe.h"
#include "core/scene.h"

namespace povscan::scene_gen {

/// The text of `workpiece.inc`: `#declare Povscan_Workpiece = union { ... }` in POV coordinates.
/// Meshes are written as mesh2.
std::string WorkpieceInclude(const Workpiece& workpiece);

/// "<x, y, z>" of a world point or direction, in POV-Ray coordinates.
std::string PovVector(const Eigen::Vector3d& v_W);
/// "<x, y, z>" of a vector already in POV-Ray coordinates (or in a frame a transform places).
std::string PovLiteral(const Eigen::Vector3d& v);
/// "transform { matrix <...> }" of an affine map on POV-Ray coordinates.
std::string PovTransform(const Eigen::Affine3d& M);

/// The POV-Ray camera vectors that reproduce an OpenCV pinhole camera at X_WC, in POV coordinates.
struct PovCamera {
  Eigen::Vector3d location, direction, right, up;
};
/// Computes them: ray(u, v) = direction + ((u + 0.5)/W - 0.5) right + (0.5 - (v + 0.5)/H) up is
/// parallel to the OpenCV ray through pixel (u, v).
PovCamera MakePovCamera(const CameraModel& camera, const RigidTransform& X_WC);

/// The distance from O below which the sheet pigment's 1/r fall-off is capped at 1, mm.
double LaserPigmentRMin(const Probe& probe);
/// The laser light's colour (its power): the pigment times this is the irradiance on a surface
/// facing O, peak_irradiance at reference_distance_mm.
double LaserSourcePower(const Probe& probe);

/// The text of one frame's .pov: camera `cam` of `probe` with the probe at X_WP, including
/// `povscan.inc` (templates) and `workpiece_include` (relative to the .pov's folder).
std::string FrameScene(const Probe& probe,
                       int cam,
                       const RigidTransform& X_WP,
                       double albedo,
                       const std::string& workpiece_include);

}  // namespace povscan::scene_gen
