#pragma once
// The adaptive two-stage scan with real renders (planner/adaptive.h for the planning steps), the
// planning-only `povscan plan`, and `povscan compare-strategies`.
//
// Output folder of an adaptive scan:
//   DIR/stage1/pass_NN/    one scan folder per stage-1 pass (its images, cloud and report)
//   DIR/stage1/supp_NN/    one per supplementary pass (an occlusion stage 1 found)
//   DIR/stage2/pass_NN/    one per stage-2 pass
//   DIR/cloud.ply          every pass merged, one best point per cell
//   DIR/plan.yaml          the passes in scan order
//   DIR/height_map.png     stage 1's height map (grey) and unmeasured cells (red)
//   DIR/coverage.png       covered / missed / unscannable surface
//   DIR/report.json        coverage, stages, passes, path_length_mm, scan_time_s,
//                          redundant_removed, ground truth of the merged cloud, plan_choice (every
//                          candidate predicted after stage 1 and the one flown)

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/scan_job.h"
#include "pipeline/strategy_table.h"
#include "planner/adaptive.h"
#include "planner/pass_window.h"
#include "planner/plan_choice.h"

namespace povscan::pipeline {

/// One pass that was (or would be) scanned.
struct PassRecord {
  std::string name;                                       ///< "stage1/pass_00", ...
  robot::PassSpec spec;                                   ///< Its geometry.
  int frames{0};                                          ///< Laser frames.
  size_t points{0};                                       ///< Points reconstructed.
  double predicted_depth_min{0}, predicted_depth_max{0};  ///< From the model (window of interest).
  planner::PassWindow window;  ///< Its window of interest, frame rate, speed and spacing.
};

/// What an adaptive scan did.
struct AdaptiveSummary {
  std::vector<PassRecord> passes;  ///< In scan order.
  int stage1_passes{0}, supplementary_passes{0}, stage2_passes{0};
  int holes_found{0};         ///< Occluded areas in the stage-1 height map.
  planner::CoverPlan stage2;  ///< The passes flown after stage 1 and their predicted cover.
  /// The candidates predicted after stage 1 and the one chosen (plan_choice: cost).
  std::optional<planner::PlanChoiceResult> choice;
  int frames{0};
  size_t points_merged{0}, points{0}, redundant_removed{0};
  double path_length_mm{0}, scan_time_s{0};  ///< Of the whole motion, transits and turns included.
  double render_seconds{0}, reconstruct_seconds{0};
  cloud::ErrorStats errors;  ///< Of the final cloud against the truth.
  /// Of every merged point, before the redundant ones are removed (as a raster keeps them all).
  cloud::ErrorStats errors_every_point;
  /// The free-space check on the merged cloud, before the redundant points are removed.
  cloud::FreeSpaceStats free_space;
  planner::CoverageResult coverage;
  double min_clearance_mm{0};
  /// A few lines for the terminal.
  std::string BriefReport() const;
};

/// Runs both stages for real: plan, render, reconstruct, re-plan, render, reconstruct, merge.
/// Every pass streams through RunPlannedScan (with `options.observers`); `--max-frames` and
/// `--sync tcp` are recorded as given and not used (the passes are planned from the data).
AdaptiveSummary RunAdaptiveScan(const SceneConfig& config,
                                const std::filesystem::path& dir,
                                const ScanOptions& options);

/// `povscan plan`: plans `strategy` (raster | spiral | adaptive) without rendering, predicting
/// with the scene's exact geometry as the model (stage 1's detections included); writes
/// DIR/plan.yaml and DIR/plan_report.json. Returns the report's text.
std::string PlanOnly(const SceneConfig& config,
                     robot::ScanPattern strategy,
                     const std::filesystem::path& dir);

/// The strategies `compare-strategies` runs, in the table's order: rasters at pass overlaps 0.2,
/// 0.4 and 0.6 along the scene's pass direction and across it, the spiral, then adaptive.
std::vector<std::string> StrategyNames(const SceneConfig& config);

/// One strategy of the comparison (`compare-strategies --only NAME`: one Slurm task): scans into
/// DIR/NAME and writes its row to DIR/NAME/strategy_row.json. Throws Error("--only") for an
/// unknown name, listing the names.
StrategyRow RunStrategy(const SceneConfig& config,
                        const std::string& name,
                        const std::filesystem::path& dir,
                        const ScanOptions& options);

/// The comparison from the rows RunStrategy wrote (`compare-strategies --tabulate`): writes
/// DIR/strategies.csv, DIR/strategies.md (and report.html). Throws Error naming the first strategy
/// that has not been run. Returns the Markdown.
std::string TabulateStrategies(const SceneConfig& config,
                               const std::filesystem::path& dir,
                               const ScanOptions& options);

/// Every strategy of StrategyNames predicted on the scene's exact geometry, as `povscan plan`
/// predicts one (no renders): coverage of the planning grid's scannable cells (ScannableCells), RMS
/// NaN, points the cells hit summed over the passes. Sizes are checked first.
std::vector<StrategyRow> PredictStrategyRows(const SceneConfig& config);

/// `povscan compare-strategies --predict`: PredictStrategyRows tabulated into DIR/strategies.csv
/// and DIR/strategies.md. Returns the rows.
std::vector<StrategyRow> PredictStrategies(const SceneConfig& config,
                                           const std::filesystem::path& dir);

/// The rows RunStrategy wrote into DIR, in StrategyNames' order. Throws Error naming the first
/// strategy that has not been run.
std::vector<StrategyRow> ReadStrategyRows(const SceneConfig& config,
                                          const std::filesystem::path& dir);

/// Throws Error (CheckWork) if any strategy of the comparison is too large to scan, before any
/// renders.
void CheckStrategies(const SceneConfig& config);

/// `povscan compare-strategies`: every strategy of StrategyNames in turn (RunStrategy), then the
/// tables (TabulateStrategies), with DIR/coverage_<name>.png. Returns the Markdown.
std::string CompareStrategies(const SceneConfig& config,
                              const std::filesystem::path& dir,
                              const ScanOptions& options);

}  // namespace povscan::pipeline
