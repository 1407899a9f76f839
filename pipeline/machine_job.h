#pragma once
// The machining job behind `povscan machine` and `povscan depthmap`: a scan folder's cloud ->
// depth map -> roughing and finishing toolpaths -> RS274/NGC programs (checked by LinuxCNC's rs274)
// -> stock-removal simulation -> comparison with the true part, and the same toolpath from the
// exact geometry to isolate what the scanner's errors cost. Options in, Summary out.
//
// Output folder layout:
//   OUT/roughing.ngc, OUT/finishing.ngc, OUT/tools.tbl   the programs and LinuxCNC's tool table
//   OUT/*.canon, OUT/*.rs274.err                         rs274's canonical output and messages
//   OUT/depth/depth.{tif,png,yaml}                       the depth map (machining/depth_map.h)
//   OUT/depth_map.png, OUT/toolpath.png, OUT/machined_minus_true.png   pictures
//   OUT/report.json, OUT/report.md                       the figures

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cloud/point_cloud.h"
#include "machining/cam_params.h"
#include "machining/depth_map.h"
#include "machining/finishing.h"
#include "machining/part_comparison.h"
#include "machining/roughing.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// A scan folder's inputs: its scene file and its cloud.
struct ScanFolder {
  SceneConfig config;                        ///< The scene the scan was made of (its truth).
  std::filesystem::path cloud;               ///< DIR/cloud.ply
  cloud::PointCloud points;                  ///< Part frame (the table frame with a table), mm.
  std::optional<double> point_error_max_mm;  ///< report.json ground_truth.max_mm, if written.
  std::optional<double> point_error_rms_mm;  ///< report.json ground_truth.rms_mm, if written.
};

/// Reads the scene file a scan folder's session names (DIR/session.json, which also checks that the
/// scene has not changed since the scan) and DIR/cloud.ply; the one place of the machining job that
/// knows the folder's layout. Throws Error if either is missing.
ScanFolder ReadScanFolder(const std::filesystem::path& dir);

/// What `povscan machine` is asked to do; unset optionals keep the parameter file's values.
struct MachineOptions {
  std::filesystem::path scan_dir, out_dir;
  std::optional<std::filesystem::path> params_file;  ///< `--params`: a machining YAML map.
  std::optional<machining::Tool> tool;               ///< `--tool`: the finishing tool.
  std::optional<machining::Tool> roughing_tool;      ///< `--roughing-tool`.
  std::optional<double> step_over;                   ///< `--step-over`: finishing, mm.
  std::optional<double> step_down;                   ///< `--step-down`: roughing, mm.
  std::optional<double> cell;                        ///< `--cell`: depth-map cell, mm.
  std::optional<double> stock_allowance;             ///< `--stock-allowance`, mm.
  bool truth{true};     ///< Compare with the exact geometry and machine it too.
  bool rs274{true};     ///< Check every program with rs274 (when it is on PATH).
  bool progress{true};  ///< Progress lines on stderr.
  int threads{0};       ///< 0: every core.
};

/// The machining parameters `options` asks for: the file's (or the defaults), then the flags.
machining::MachiningParams ResolveMachiningParams(const MachineOptions& options);

/// One program and its check by rs274.
struct ProgramSummary {
  std::string name;            ///< roughing | finishing
  std::filesystem::path file;  ///< The .ngc.
  size_t moves{0};
  double feed_length_mm{0}, rapid_length_mm{0};
  bool checked{false};            ///< rs274 ran on it.
  bool interpreted_equal{false};  ///< Its canonical moves are the intended ones.
  int rs274_exit{-1};
  double max_deviation_mm{0};
  std::string difference;            ///< The first difference, when any.
  bool simulated_from_rs274{false};  ///< The simulation swept rs274's moves (else povscan's).
};

/// The machined part against the truth (one of: from the scan, from the exact geometry).
struct MachinedFigures {
  machining::GougeStats gouge;
  machining::ResidualStats seen;            ///< Where the scan saw the part.
  machining::ResidualStats seen_reachable;  ///< ... and the tool finishes it (see docs).
  machining::ResidualStats scallop;        ///< Cusp heights on flats (machining/part_comparison.h).
  machining::ResidualStats flat_residual;  ///< Machined minus true on the same flats.
  double roughing_left_mm3{0};             ///< Stock above the part after roughing.
  double roughing_left_mean_mm{0};         ///< Its mean thickness over the region.
  int64_t rapid_cuts{0};                   ///< Cells a rapid cut (a crash; should be 0).
};

/// What the job found.
struct MachineSummary {
  machining::MachiningParams params;  ///< As used.
  machining::DepthComparison depth;   ///< Depth map against the truth.
  machining::ToolSurface surface;     ///< (hole figures)
  std::vector<machining::RoughingLevel> levels;
  std::vector<std::string> unmachined;  ///< Pockets a tool does not fit, one sentence each.
  std::vector<ProgramSummary> programs;
  double stock_top_mm{0}, safe_z_mm{0};
  double sim_cell_mm{0};
  double scallop_analytic_mm{0}, scallop_mean_analytic_mm{0};
  std::optional<MachinedFigures> scan_based, truth_based;
  /// Scan- against truth-based finishing cutter locations, over the drop points whose footprint
  /// the scan observed.
  machining::ClDistance cl;
  machining::ResidualStats scan_vs_truth_machined;  ///< Scan-machined minus truth-machined, seen.
  /// Largest |scan - truth| of the tools' surfaces over the cells the scan observed.
  double tool_surface_error_max_mm{0};
  std::optional<double> point_error_max_mm;  ///< The scan's own (report.json).
  double seconds{0};
  /// A few lines for the terminal.
  std::string BriefReport() const;
};

/// Runs the whole job and writes OUT. Throws Error on bad input (an empty scan, bad parameters,
/// a grid or path past its limit); pockets a tool does not fit are left unmachined and listed in
/// `unmachined` (the CLI turns them into exit 2 unless told otherwise).
MachineSummary RunMachineJob(const MachineOptions& options);

/// `povscan depthmap`: the depth map of a scan folder and its comparison with the truth, into OUT
/// (OUT/depth.{tif,png,yaml}, OUT/depth_map.png, OUT/depth_report.json).
machining::DepthComparison RunDepthMapJob(const std::filesystem::path& scan_dir,
                                          const std::filesystem::path& out_dir,
                                          double cell);

}  // namespace povscan::pipeline
