#pragma once
// The rows of `povscan compare-strategies` and what they say against #18's targets: the adaptive
// strategy's coverage, time and RMS against the cheapest raster that reaches its coverage, along
// the scene's pass direction and in either direction.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "robot/scan_path.h"

namespace povscan::pipeline {

/// One strategy's line in the comparison.
struct StrategyRow {
  std::string name;          ///< raster_<x|y>_o<overlap %>, spiral, adaptive.
  int passes{0}, frames{0};  ///< Passes (spiral: turns) and laser frames.
  size_t points{0};          ///< Points in the cloud (predicted: the predicted hits).
  double path_mm{0};         ///< Path of the laser origin, transits included.
  double time_s{0};          ///< Scan time of the simulated motion.
  double coverage{0};        ///< Share (0-1) of the scannable surface covered.
  double rms{0};             ///< RMS error against the truth, mm (NaN: predicted, no cloud).
  /// The RMS over every point before redundant ones are removed (adaptive; a raster keeps all).
  double rms_every_point{std::numeric_limits<double>::quiet_NaN()};
};

/// The adaptive row against the rasters (#18's targets).
struct StrategyVerdict {
  double adaptive_coverage{0}, adaptive_time_s{0}, adaptive_rms{0};
  double adaptive_rms_every_point{0};  ///< Before its redundant points are removed.
  double best_raster_coverage{0};      ///< Over the rasters in either direction.
  /// The cheapest raster with at least the adaptive coverage, in either direction / along the
  /// scene's pass direction (none if no raster reaches it).
  std::optional<StrategyRow> cheapest_any, cheapest_along;
  double best_along_coverage{0};  ///< Over the rasters along the pass direction.
  /// The raster covering most, in either direction (the cheaper of equals): what the adaptive
  /// time is fairly held against where no raster reaches the adaptive coverage.
  std::optional<StrategyRow> best_raster;

  /// Coverage >= `target` (0.995) and at least the best raster's.
  bool CoverageHolds(double target = 0.995) const;
  /// Time <= `ratio` x the cheapest raster in either direction reaching the coverage (true, and
  /// vacuous, if none reaches it: see best_raster).
  bool TimeHoldsAny(double ratio = 1.0) const;
  /// Time <= `ratio` x the cheapest raster along the pass direction reaching it (true if none).
  bool TimeHoldsAlong(double ratio = 0.7) const;
  /// RMS <= that of the cheapest raster reaching the coverage in either direction (if none, the
  /// best-covering raster's); nullopt when the rows are predicted (no RMS).
  std::optional<bool> RmsHolds() const;
  /// RmsHolds over every merged adaptive point (the cloud a raster's is like).
  std::optional<bool> RmsHoldsEveryPoint() const;
  /// The raster the RMS is held against.
  std::optional<StrategyRow> rms_reference;
};

/// The verdict of `rows` (the adaptive strategy's last; throws Error otherwise).
StrategyVerdict JudgeStrategies(const std::vector<StrategyRow>& rows,
                                robot::PassAxis pass_direction);

/// The comparison as CSV and Markdown.
struct StrategyTables {
  std::string csv;       ///< One row per strategy (or part), every number in full.
  std::string markdown;  ///< The table rounded for reading, and the verdicts.
};

/// `v` in fixed notation with `precision` decimals, or "-" for NaN (a predicted row's RMS).
std::string FixedOrDash(double v, int precision);

/// The table of `rows` (the adaptive strategy's last) and, in the Markdown, the verdicts: the
/// cheapest raster with at least the adaptive coverage along `pass_direction` and in either
/// direction, and the adaptive time as a share of it (or that no raster reaches it).
StrategyTables TabulateStrategies(const std::vector<StrategyRow>& rows,
                                  robot::PassAxis pass_direction);

}  // namespace povscan::pipeline
