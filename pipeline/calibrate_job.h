#pragma once
// `povscan calibrate CONFIG -o DIR`: calibrates a scene's scanner from rendered target images, as
// a user calibrates the real one, and scores every estimate against the truth. Options in,
// Summary out.
//
// Output folder layout:
//   DIR/scenes/*.pov, DIR/images/*.png   the calibration frames (flood light, then laser)
//   DIR/sensor/*.tif                     with a `sensor:` block: what the estimators saw
//   DIR/calibration.yaml                 the estimate (cv::FileStorage, calib/calibration_file.h)
//   DIR/calibration.json, .md            every estimated parameter against the truth
//
// The config (examples/calibrate.yaml):
//   scene: step_block.yaml      # the scanner to calibrate: probe, robot, sensor, render
//   targets: [ {pattern: chessboard, ...}, {pattern: circle_grid, ...} ]   # the first one is
//                               # used for everything; the others give intrinsics to compare
//   views: { standoff_mm: 155, depths_mm: [-20, 0, 20], tilts_deg: [0, 20], azimuths: 4,
//            roll_deg: 15 }
//   laser_plane: { inlier_mm: 0.05, iterations: 500 }
//   bundle: { refine_intrinsics: true, fix_k3: true, max_iterations: 100 }
//   flood_irradiance: 0.9
//   corner_refinement: symmetry    # or none (findChessboardCornersSB's own), subpix (cornerSubPix)
//   render: {...}, sensor: {...}   # optional: replace the scene's for the calibration images
//   method: chessboard             # chessboard | sheet_of_light | both
//   sheet_of_light: {...}          # with sheet_of_light or both (pipeline/sheet_of_light_job.h)
//
// `method: sheet_of_light` (or both) also writes DIR/sheet_of_light/ (the target's scan) and
// DIR/calibration_sheet_of_light.yaml (the same layout as calibration.yaml), and its figures
// (named sheet_of_light.*) join calibration.json and .md.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "calib/calibration_file.h"
#include "calib/estimation.h"
#include "calib/robot_bundle.h"
#include "calib/target_detection.h"
#include "core/calibration_target.h"
#include "pipeline/scene_config.h"
#include "pipeline/sheet_of_light_job.h"
#include "scene_gen/shard.h"

namespace povscan::pipeline {

/// The probe poses a target is viewed from.
struct CalibrationViews {
  double standoff_mm{155};                    ///< Laser origin O to the target's centre along z_P.
  std::vector<double> depths_mm{-20, 0, 20};  ///< Added to the standoff.
  std::vector<double> tilts_deg{0, 20};       ///< Angle of z_P from the target's normal.
  int azimuths{4};                            ///< Tilt directions per non-zero tilt.
  double roll_deg{15};       ///< The probe turns about z_P by +-roll_deg, alternately...
  bool golden_rolls{false};  ///< ...or by rolls spread over [-roll_deg, roll_deg] (golden ratio).
};

/// Which calibration procedure a run uses.
enum class CalibrationMethod {
  kChessboard,    ///< Planar targets seen from many views (Zhang, hand-eye, the laser plane).
  kSheetOfLight,  ///< One scan of the ramp-and-pyramid target (HALCON's method).
  kBoth,          ///< The chessboard, then the sheet-of-light method started from its estimate.
};
/// Names: chessboard, sheet_of_light, both.
const EnumNames<CalibrationMethod>& CalibrationMethodNames();

/// A calibration run's configuration.
struct CalibrateConfig {
  std::filesystem::path file;  ///< The YAML file.
  SceneConfig scene;           ///< `scene:` the scanner (its workpiece is not used).
  CalibrationMethod method{CalibrationMethod::kChessboard};  ///< `method:`
  std::vector<CalibrationTarget> targets;  ///< `targets:` at least one (not for sheet_of_light).
  CalibrationViews views;                  ///< `views:`
  calib::PlaneFitParams plane;             ///< `laser_plane:`
  calib::RobotBundleParams bundle;         ///< `bundle:` the refinement with the robot's poses
  double flood_irradiance{0.9};            ///< `flood_irradiance:`
  /// `corner_refinement:` symmetry | none | subpix (calib/target_detection.h); symmetry's
  /// corners are 3 x closer to the truth on the renders than findChessboardCornersSB's.
  calib::CornerRefinement corner_refinement{calib::CornerRefinement::kSymmetry};
  /// `sheet_of_light:` required by method sheet_of_light and both, refused otherwise.
  std::optional<SheetOfLightConfig> sheet_of_light;
};

/// Loads and checks a calibration config. Throws Error for bad input.
CalibrateConfig LoadCalibrateConfig(const std::filesystem::path& file);

/// Probe poses X_WP looking at `target`'s centre, per `views`.
std::vector<RigidTransform> PlanCalibrationViews(const CalibrationViews& views,
                                                 const CalibrationTarget& target);

/// Options of a calibration run.
struct CalibrateOptions {
  std::optional<int> processes;  ///< Overrides `render.processes`.
  bool progress{true};           ///< Progress on stderr.
  /// `calibrate --shard K/N`: render only the K-th of N shards of the images (image i when
  /// i mod N = K) and estimate nothing; a run without it then reuses them.
  std::optional<scene_gen::ShardSpec> shard;
};

/// One estimated figure against the truth.
struct Scored {
  std::string name;  ///< E.g. "cam0.fx".
  double estimate{0}, truth{0};
  std::string unit;     ///< "px", "mm", "deg", "um", "" (coefficients).
  double error{0};      ///< |estimate - truth| in `unit` (or the figure's own error measure).
  double error_pct{0};  ///< 100 |error / truth|, 0 when the truth is 0.
};

/// What a calibration run found.
struct CalibrateSummary {
  calib::ProbeCalibration calibration;  ///< What was written to calibration.yaml.
  std::vector<Scored> scores;           ///< Every figure against the truth.
  int views{0}, images{0};              ///< Views of the first target; images rendered in all.
  /// With the sheet-of-light method: its estimate (calibration_sheet_of_light.yaml) and RMS.
  std::optional<calib::ProbeCalibration> sheet_of_light;
  double sheet_of_light_rms_mm{0};         ///< HALCON's one figure: RMS distance to the target, mm.
  std::vector<std::string> hand_eye_best;  ///< The best hand-eye method (by rotation error).
  /// A few lines for the terminal.
  std::string BriefReport() const;
  /// The score named `name` (throws std::out_of_range when there is none).
  const Scored& Score(const std::string& name) const;
};

/// The images a calibration of `config` renders (every view of every target, flood light, and
/// the laser on the first target's views, per camera). Throws Error for a method other than
/// chessboard (the sheet-of-light scan is not sharded).
int CalibrationRenders(const CalibrateConfig& config);

/// Renders, detects, estimates, scores and writes the calibration into `dir`. With a shard, only
/// renders it (the summary's `images` counts them). Throws Error naming --shard for a shard that
/// would render nothing.
CalibrateSummary RunCalibration(const CalibrateConfig& config,
                                const std::filesystem::path& dir,
                                const CalibrateOptions& options);

/// The probe to reconstruct `config`'s scans with, from a calibration file: the file is read and
/// checked against the scene's probe (calib::ProbeFromCalibration). Throws Error for a file of
/// the wrong schema or for another probe.
Probe CalibratedProbe(const SceneConfig& config, const std::filesystem::path& calibration_file);

}  // namespace povscan::pipeline
