#pragma once
// Machining parameters with the names CAM users know (tool diameter and type, step-down,
// step-over, feed rate, plunge rate, spindle speed, safe height, stock allowance), loaded from a
// `machining:` YAML map. Lengths in mm, feeds in mm/min, spindle speeds in rpm.
//
//   machining:
//     stock_allowance: 0.3        # left on the part by roughing
//     stock_top_margin: 1         # the stock's top above the part's highest point
//     safe_height: 5              # retract plane above the stock's top
//     depth_map: { cell: 0.25, guard_cells: 1 }
//     roughing:  { tool_type: flat, tool_diameter: 6, tool_number: 1, step_down: 2,
//                  step_over: 0, feed_rate: 1200, plunge_rate: 300, spindle_speed: 12000 }
//     finishing: { tool_type: ball, tool_diameter: 6, tool_number: 2, step_over: 0.5,
//                  sample_step: 0, feed_rate: 1000, plunge_rate: 300, spindle_speed: 12000 }
//     simulation: { cell: 0.05, gouge_tolerance: 0.02 }

#include <cstdint>
#include <string>

#include "core/yaml_reader.h"

namespace povscan::machining {

/// The end of a milling cutter.
enum class ToolType {
  kBall,  ///< Ball-end mill: a hemisphere of the tool's radius.
  kFlat,  ///< Flat-end (square) mill: a flat disc of the tool's radius.
};

/// "ball" / "flat".
const char* ToolTypeName(ToolType type);
/// Parses "ball" or "flat"; throws Error(source) otherwise.
ToolType ParseToolType(const std::string& text, const std::string& source);

/// A cutter with a vertical axis. Its controlled point is the tip (the lowest point on the axis).
struct Tool {
  ToolType type{ToolType::kBall};  ///< `tool_type`
  double diameter{6};              ///< `tool_diameter`, mm.
  int number{1};                   ///< `tool_number`: the T and H words and the tool-table row.

  /// Half the diameter, mm.
  double Radius() const { return diameter / 2; }
  /// E.g. "6 mm ball".
  std::string Describe() const;
};

/// Parses "ball:6" or "flat:10" (type and diameter in mm); throws Error(source) otherwise.
Tool ParseToolSpec(const std::string& spec, const std::string& source);

/// How the scan's cloud becomes a depth map (machining/depth_map.h).
struct DepthMapParams {
  double cell{0.25};  ///< `cell`: side of a depth-map cell, mm.
  /// `guard_cells`: the surface the tools see is the highest measured point within this many
  /// cells of each cell (a grey dilation), so edges and slopes between points are never cut.
  int guard_cells{1};
};

/// Z-level roughing (machining/roughing.h).
struct RoughingParams {
  bool enabled{true};                ///< `enabled`
  Tool tool{ToolType::kFlat, 6, 1};  ///< `tool_type`, `tool_diameter`, `tool_number`
  double step_down{2};               ///< `step_down`: mm between z-levels.
  /// `step_over`: mm between the rings of a level, at most the tool's radius; 0: 40 % of the
  /// tool's diameter.
  double step_over{0};
  /// The step-over used: `step_over`, or 0.4 x the tool diameter when it is 0.
  double UsedStepOver() const { return step_over > 0 ? step_over : 0.4 * tool.diameter; }
  double feed_rate{1200};       ///< `feed_rate`, mm/min.
  double plunge_rate{300};      ///< `plunge_rate`, mm/min.
  double spindle_speed{12000};  ///< `spindle_speed`, rpm.
};

/// Drop-cutter raster finishing (machining/finishing.h).
struct FinishingParams {
  bool enabled{true};                ///< `enabled`
  Tool tool{ToolType::kBall, 6, 2};  ///< `tool_type`, `tool_diameter`, `tool_number`
  double step_over{0.5};             ///< `step_over`: mm between raster lines (along y).
  double sample_step{0};    ///< `sample_step`: mm between drop points on a line; 0: the map's cell.
  double feed_rate{1000};   ///< `feed_rate`, mm/min.
  double plunge_rate{300};  ///< `plunge_rate`, mm/min.
  double spindle_speed{12000};  ///< `spindle_speed`, rpm.
};

/// The stock-removal simulation and the comparison with the true part (machining/stock_sim.h).
struct SimulationParams {
  double cell{0.05};  ///< `cell`: the finest simulation cell, mm (made to divide the step-over).
  double gouge_tolerance{0.02};  ///< `gouge_tolerance`: a deeper cut into the part is a gouge, mm.
};

/// Everything `povscan machine` needs besides the scan.
struct MachiningParams {
  double stock_allowance{0.3};          ///< `stock_allowance`: left on the part by roughing, mm.
  double stock_top_margin{1};           ///< `stock_top_margin`: stock top above the part's top, mm.
  double safe_height{5};                ///< `safe_height`: retract plane above the stock top, mm.
  int64_t max_path_points{20'000'000};  ///< `max_path_points`: refused past this many moves.
  DepthMapParams depth_map;             ///< `depth_map:`
  RoughingParams roughing;              ///< `roughing:`
  FinishingParams finishing;            ///< `finishing:`
  SimulationParams simulation;          ///< `simulation:`
};

/// Reads a `machining:` map (every key optional; unknown keys are errors).
MachiningParams LoadMachiningParams(const YamlNode& node);

/// Checks values set outside YAML (command-line overrides): positive diameters, step-over and
/// step-down, a roughing step-over no wider than its tool. Throws Error naming `source`.
void CheckMachiningParams(const MachiningParams& params, const std::string& source);

}  // namespace povscan::machining
