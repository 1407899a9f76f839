#pragma once
// The scan of a one-scan sheet-of-light calibration (`method: sheet_of_light` of `povscan
// calibrate`): the ramp-and-pyramid target (core/sheet_of_light_target.h) scanned along one
// linear pass by the scene's robot and probe, through the ordinary scan job (reach, joint limits
// and collisions checked before anything renders), and the stripes it extracted collected with
// the robot's flange poses. The estimation itself is calib/sheet_of_light.h.
//
// The `sheet_of_light:` block of a calibrate config (defaults shown):
//   sheet_of_light:
//     target: { plate_width_mm: 48, plate_length_mm: 70, ..., pose: { xyz: [0, 0, 0] } }
//     standoff_mm: 150        # laser origin above the target's highest point
//     profile_step_mm: 0.5    # scan travel between laser frames
//     column_step: 2          # every N-th sensor column's stripe sample is used
//     start: design           # design | chessboard (method: both only)
//     perturbation: { rotation_deg: 0.25, translation_mm: 0.25, plane_deg: 0.15, plane_mm: 0.15,
//                     focal_pct: 0 }   # the design start's error (design start only)
//     estimation: { intrinsics: fixed, outlier_mm: 0.05, start_outlier_mm: 2, edge_mm: 0.3,
//                   rounds: 12, max_evaluations: 20000 }

#include <filesystem>
#include <optional>

#include "calib/sheet_of_light.h"
#include "core/sheet_of_light_target.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// Where the sheet-of-light estimation starts.
enum class SheetOfLightStart {
  kDesign,      ///< The probe file's design values, perturbed by `perturbation`.
  kChessboard,  ///< The chessboard procedure's estimate (`method: both`).
};
/// Names: design, chessboard.
const EnumNames<SheetOfLightStart>& SheetOfLightStartNames();

/// The error put on the design values to start from (a probe is never built exactly to them).
struct StartPerturbation {
  double rotation_deg{0.25};    ///< Each camera turned on the flange.
  double translation_mm{0.25};  ///< Each camera moved on the flange.
  double plane_deg{0.15};       ///< The laser plane turned.
  double plane_mm{0.15};        ///< The laser plane moved along its normal.
  double focal_pct{0};          ///< fx scaled by 1 + p/100, fy by 1 - p/100.
};

/// The `sheet_of_light:` block.
struct SheetOfLightConfig {
  SheetOfLightTarget target;    ///< `target:` its geometry and its (known) pose in the world.
  double standoff_mm{150};      ///< Laser origin above the target's highest point.
  double profile_step_mm{0.5};  ///< Travel between laser frames.
  int column_step{2};           ///< Every N-th sensor column's sample enters the estimation.
  SheetOfLightStart start{SheetOfLightStart::kDesign};  ///< `start:`
  StartPerturbation perturbation;                       ///< `perturbation:` (design start)
  calib::SheetOfLightParams estimation;                 ///< `estimation:`
};

/// Loads `sheet_of_light:` (strict: unknown keys are errors).
SheetOfLightConfig LoadSheetOfLightConfig(const YamlNode& node);

/// The scene the target is scanned in: `scene`'s probe, robot, render, sensor and extractor, the
/// target as its workpiece, one linear pass along y over it.
SceneConfig SheetOfLightScene(const SceneConfig& scene, const SheetOfLightConfig& config);

/// What the scan delivered.
struct SheetOfLightScan {
  std::vector<calib::SheetOfLightProfile> profiles;  ///< Per frame and camera.
  int frames{0}, images{0};
  size_t samples{0};  ///< Stripe samples kept (every column_step-th column).
};

/// Scans the target into `dir` (a scan folder: images, cloud and report with the true probe) and
/// collects each image's stripe with the flange pose of its frame. Throws Error for a target the
/// robot cannot scan (reach, collisions).
SheetOfLightScan ScanSheetOfLightTarget(const SceneConfig& scene,
                                        const SheetOfLightConfig& config,
                                        const std::filesystem::path& dir,
                                        std::optional<int> processes,
                                        bool progress);

/// The design start: the probe's cameras on its designed tool and the plane y_P = 0 in camera 0,
/// moved by `p` (deterministic directions, camera 1 the other way).
calib::SheetOfLightState DesignStart(const Probe& probe, const StartPerturbation& p);

}  // namespace povscan::pipeline
