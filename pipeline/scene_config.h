#pragma once
// A whole scene file: workpiece, probe, scan, and the optional render and extractor settings.

#include <filesystem>
#include <optional>
#include <string>

#include "cloud/rejection.h"
#include "core/probe.h"
#include "core/scene.h"
#include "core/work_limits.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_extractor.h"
#include "planner/adaptive.h"
#include "planner/coverage.h"
#include "robot/arm_plan.h"
#include "robot/scan_path.h"
#include "scene_gen/overview.h"
#include "scene_gen/povray_runner.h"
#include "sync/controller_sim.h"
#include "sync/pose_interpolation.h"

namespace povscan::pipeline {

/// Everything a scene file says.
struct SceneConfig {
  std::filesystem::path file;                  ///< The YAML file (absolute).
  std::vector<std::filesystem::path> inputs;   ///< Every file read: this one, the probe, meshes.
  Workpiece workpiece;                         ///< `workpiece:`
  Probe probe;                                 ///< `probe:` a path or the same keys inline.
  robot::ScanParams scan;                      ///< `scan:`
  std::optional<robot::RobotPlacement> robot;  ///< `robot:` (optional): the arm carrying the probe.
  std::optional<robot::RotaryTable> table;     ///< `table:` (optional); its disc joins the scene.
  scene_gen::RenderParams render;              ///< `render:` (optional)
  scene_gen::OverviewParams overview;          ///< `overview:` (optional): the teaching camera.
  planner::AdaptiveParams adaptive;            ///< `adaptive:` (optional): the two-stage strategy.
  planner::CoverageParams coverage;            ///< `coverage:` (optional): how it is measured.
  image_proc::ExtractorParams extractor;       ///< `extractor:` (optional)
  cloud::RobustParams robust;               ///< `robust:` (optional; on by default, docs/robust.md)
  image_proc::SensorParams sensor;          ///< `sensor:` (optional; default: ideal, no noise)
  sync::ControllerParams controller;        ///< `sync.controller:` (optional; for --sync tcp)
  sync::InterpolationParams interpolation;  ///< `sync.interpolation:` (optional)
};

/// Loads and checks a scene file. Relative paths resolve against the file's folder. The plans
/// made from it are checked against `limits` (scan.budget; the CLI's --limit raises them).
SceneConfig LoadSceneConfig(const std::filesystem::path& file, const WorkLimits& limits = {});

/// As LoadSceneConfig, from YAML text; `name` stands for the file in messages and relative paths
/// resolve against its folder (the fuzz target's entry point).
SceneConfig LoadSceneConfigText(const std::string& text,
                                const std::filesystem::path& name,
                                const WorkLimits& limits = {});

}  // namespace povscan::pipeline
