#pragma once
// Scene plus pose -> POV-Ray scene text. The workpiece goes into one include shared by all
// frames; each (frame, camera) gets a small .pov that places the camera and the laser.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "core/probe.h"
#include "core/scene.h"

namespace povscan::scene_gen {

/// The text of `workpiece.inc`: `#declare Povscan_Workpiece = union { ... }` in POV coordinates.
/// Meshes are written as mesh2. Parts with materials (not UniformLambertian) are declared one by
/// one, and the macro `Povscan_Workpiece_Materials()` unites them under the sheet's textures.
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

/// The name of camera `camera`'s lens include, "lens_<name>.inc" (see LensMeshInclude).
std::string LensIncludeName(const CameraModel& camera);

/// A camera with lens distortion is rendered with POV-Ray 3.7's mesh_camera, distribution 0: the
/// ray of image pixel (x, y) starts at the centroid of face y * image_width + x of the mesh and
/// runs along that face's normal (docs/lens_distortion.md). This is the text of that mesh, in the
/// camera frame C: `#declare Povscan_Lens_<name> = mesh2 {...}` with one face per rendered sample
/// of rows [first_row, last_row] rendered `supersample` x `supersample` times, its centroid at the
/// camera centre and its normal the exact (undistorted) ray of the sample's centre; rows above the
/// window get a placeholder face. Throws Error if a pixel has no ray.
std::string LensMeshInclude(const CameraModel& camera,
                            int first_row,
                            int last_row,
                            int supersample);

/// The three vertices, in C, of the lens mesh's face for the ray through pixel (u, v), as POV-Ray
/// will store them (single precision) and in the order that makes its face normal +ray.
std::array<Eigen::Vector3f, 3> LensFace(const CameraModel& camera, double u, double v);

/// Writes the lens include of every distorted camera of `probe` into `scene_dir` (rows[k] is
/// camera k's window, rendered `supersample` times; a file is rewritten only when it changed) and
/// returns a hash of their texts for the render cache; "" (nothing written) without distortion.
/// Refuses POV-Ray's own antialiasing (`antialias` other than "none"), whose sub-pixel rays would
/// be sent to neighbouring faces.
std::string WriteLensIncludes(const Probe& probe,
                              const std::vector<std::array<int, 2>>& rows,
                              int supersample,
                              const std::string& antialias,
                              const std::filesystem::path& scene_dir);

/// The camera lines of a scene: the pinhole camera of MakePovCamera, or with distortion the lens
/// include and the mesh camera placed at X_WC.
std::string CameraStatement(const CameraModel& camera, const RigidTransform& X_WC);

/// The text of one frame's .pov: camera `cam` of `probe` with the probe at X_WP, including
/// `povscan.inc` (templates) and `workpiece_include` (relative to the .pov's folder), the whole
/// workpiece Lambertian of `albedo`. A camera with distortion is a mesh_camera and includes its
/// lens include (WriteLensIncludes).
std::string FrameScene(const Probe& probe,
                       int cam,
                       const RigidTransform& X_WP,
                       double albedo,
                       const std::string& workpiece_include);

/// The same for `workpiece`'s materials: the text above when it is UniformLambertian, else the
/// sheet's pattern declared (Povscan_Sheet) and the parts under their sheet textures
/// (docs/materials.md).
std::string FrameScene(const Probe& probe,
                       int cam,
                       const RigidTransform& X_WP,
                       const Workpiece& workpiece,
                       const std::string& workpiece_include);

}  // namespace povscan::scene_gen
