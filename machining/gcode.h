#pragma once
// RS274/NGC programs for a 3-axis mill, as LinuxCNC reads them, and the check of a program by
// LinuxCNC's own standalone interpreter `rs274` (Debian's linuxcnc-uspace):
//   rs274 -t TOOL.tbl -g PROGRAM.ngc CANON.txt
// interprets the program in batch mode and writes one canonical machining call per line, e.g.
//   26 N..... STRAIGHT_FEED(1.0000, 2.0000, -1.5000, 0.0000, 0.0000, 0.0000)
// ParseCanonical reads those calls back so that the moves LinuxCNC would make can be compared with
// the toolpath povscan meant. The interpreter starts at X0 Y0 Z0; every program first retracts
// (G0 Z at the safe height), then states X, Y and Z on every move.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "machining/toolpath.h"

namespace povscan::machining {

/// The program for `path`: G21 G90 G17 G94 G40 G49 G80, the tool change and length offset
/// (T M6 G43 H), the spindle (S M3), a retract to safe_z, the moves, a retract, M5 and M30.
/// `comments` become ( ) lines at the top.
std::string WriteNgc(const Toolpath& path, const std::vector<std::string>& comments = {});

/// A LinuxCNC tool table for `tools`: "T<n> P<n> D<diameter> Z0 ;<description>" per tool.
std::string ToolTable(const std::vector<Tool>& tools);

/// What the interpreter did with a program.
struct Interpretation {
  int exit_code{-1};            ///< rs274's exit status (0: the program ran to its end).
  std::string errors;           ///< What it wrote on stderr (its error messages).
  std::vector<Move> moves;      ///< Every STRAIGHT_TRAVERSE / STRAIGHT_FEED, in order.
  std::vector<int> tools;       ///< Every SELECT_TOOL (the T word).
  int tool_changes{0};          ///< CHANGE_TOOL calls (M6).
  std::vector<double> spindle;  ///< Every SET_SPINDLE_SPEED.
  bool millimetres{false};      ///< USE_LENGTH_UNITS(CANON_UNITS_MM) came first.
  bool spindle_on{false};       ///< START_SPINDLE_CLOCKWISE came before the first feed.
  bool program_end{false};      ///< PROGRAM_END came.
  int arcs{0};                  ///< ARC_FEED calls (povscan writes none).
};

/// Parses rs274's canonical output (the text of its output file).
Interpretation ParseCanonical(const std::string& text);

/// The rs274 program on PATH, if any.
std::optional<std::filesystem::path> FindRs274();

/// Runs rs274 on `program` with `tool_table`, writing its canonical output and messages beside
/// the program (PROGRAM.canon, PROGRAM.rs274.err); kills it after `timeout_s`. Throws Error if
/// rs274 cannot be started.
Interpretation RunRs274(const std::filesystem::path& rs274,
                        const std::filesystem::path& program,
                        const std::filesystem::path& tool_table,
                        double timeout_s = 300);

/// The interpreted moves against the intended ones.
struct PathCheck {
  bool equal{false};             ///< Same moves, kinds and feeds, within the tolerance.
  size_t moves_intended{0};      ///< In the toolpath.
  size_t moves_interpreted{0};   ///< After the initial retract.
  double max_deviation_mm{0};    ///< Largest coordinate difference over the moves compared.
  std::string first_difference;  ///< Empty when equal.
};

/// Compares rs274's moves (its first: the retract from X0 Y0 Z0) with `path`'s, coordinates within
/// `tolerance_mm`, feeds within 0.01 mm/min, and checks units, tool, spindle and program end.
PathCheck CompareWithIntended(const Interpretation& run,
                              const Toolpath& path,
                              double tolerance_mm = 0.6 * kNgcResolution);

}  // namespace povscan::machining
