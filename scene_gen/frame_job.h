#pragma once
// The render job of one camera image: the frame's scene text (pov_writer.h) and where the scene
// and the image go, with the window of interest and the cache key of what the scene includes.
// Every job that renders probe images (scans, adaptive passes, validation targets) is built here.

#include <array>
#include <filesystem>
#include <string>

#include "core/probe.h"
#include "core/scene.h"
#include "scene_gen/povray_runner.h"

namespace povscan::scene_gen {

/// Writes `file` (the workpiece include every frame's scene reads) when its content differs, and
/// returns the dependency key of the frames that include it: the include and the templates.
std::string WriteWorkpieceInclude(const Workpiece& workpiece, const std::filesystem::path& file);

/// The job rendering camera `cam` of `probe` at pose X_TP (the probe relative to the part) into
/// `image_file`, rows [rows[0], rows[1]] only, `workpiece`'s materials; the scene (written as
/// `scene_file`) includes "workpiece.inc" from its own folder (and, for a camera with distortion,
/// its lens include: WriteLensIncludes, whose hash belongs in `dependency_key`).
RenderJob FrameJob(const Probe& probe,
                   int cam,
                   const RigidTransform& X_TP,
                   const Workpiece& workpiece,
                   const std::filesystem::path& scene_file,
                   const std::filesystem::path& image_file,
                   std::array<int, 2> rows,
                   const std::string& dependency_key);

}  // namespace povscan::scene_gen
