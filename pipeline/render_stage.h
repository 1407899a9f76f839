#pragma once
// Poses -> POV-Ray scenes -> images: the render jobs of a planned scan (one per frame and camera,
// plus the teaching overview's pictures), and running them, each image reported as soon as it is
// on disk.

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "pipeline/scan_events.h"
#include "pipeline/scene_config.h"
#include "robot/arm_plan.h"
#include "scene_gen/povray_runner.h"
#include "scene_gen/provenance.h"

namespace povscan::pipeline {

/// A scan planned and checked, ready to render: its session and what planning produced besides.
struct PlannedScan {
  ScanSession session;                ///< Frames, images, window, settings, figures.
  robot::ScanPlan plan;               ///< The whole motion.
  std::optional<robot::ArmPlan> arm;  ///< The joints, with `robot:`.
};

/// The file stem of frame `frame`'s image from camera `cam`: f000012_cam1.
std::string FrameName(int frame, int cam);

/// The render jobs of `scan` into `dir`: first one per session image (same order), then the
/// overview pictures (every `scan.session.used.overview_every` frames). Writes
/// DIR/scenes/workpiece.inc when its content changed.
std::vector<scene_gen::RenderJob> RenderJobs(const SceneConfig& config,
                                             const PlannedScan& scan,
                                             const std::filesystem::path& dir);

/// The render settings of `config` with the command line's overrides.
scene_gen::RenderParams RenderSettings(const SceneConfig& config,
                                       std::optional<int> processes,
                                       std::optional<int> threads);

/// What rendered `jobs` (the first one's provenance without its key and rows): nullopt for none.
std::optional<scene_gen::ImageProvenance> RenderProvenance(
    const std::vector<scene_gen::RenderJob>& jobs, const scene_gen::RenderParams& params);

/// Renders `jobs`; for each session image (job index < images) that is on disk, emits
/// ImageRendered and calls `on_image(index)` (which may be empty).
scene_gen::RenderStats RenderImages(const std::vector<scene_gen::RenderJob>& jobs,
                                    const scene_gen::RenderParams& params,
                                    const ScanSession& session,
                                    ScanEvents* events,
                                    const std::function<void(int)>& on_image);

}  // namespace povscan::pipeline
