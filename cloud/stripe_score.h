#pragma once
// Scoring an extracted stripe profile against the exact truth, column by column, with the
// metrics `povscan validate` reports: bias, RMS and 99th percentile of the row error in pixels,
// the false-detection and dropout rates, and the 3D error after triangulation. Columns can be
// averaged in blocks by a straight-line fit before scoring (O'Gorman, "Subpixel precision of
// straight-edge shapes for registration and measurement", IEEE TPAMI 18(7), 1996): the fitted
// line's value at the block's centre column is the mean of the block's estimates.

#include <vector>

#include "cloud/ground_truth.h"
#include "core/probe.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::cloud {

/// What is scored and how.
struct StripeScoreParams {
  int first_column{0};   ///< Columns [first_column, last_column] are scored.
  int last_column{-1};   ///< -1: the profile's last column.
  int average_px{1};     ///< Columns per straight-line block (1: no averaging).
  double match_px{2.0};  ///< A detection farther than this from the valid truth is false.
};

/// Raw sums of a scoring, so that several profiles (repeats, images) can be pooled exactly.
struct StripeScore {
  size_t truth_valid{0};       ///< Scored columns with a valid true crossing.
  size_t detected{0};          ///< Scored columns with a detection.
  size_t false_detections{0};  ///< Detections without a valid crossing within match_px.
  size_t missed{0};            ///< Valid crossings without a detection.
  std::vector<double> err_px;  ///< Signed row error per (averaged) sample, px.
  std::vector<double> err_mm;  ///< 3D distance per sample between estimate and truth, mm.
  /// Adds another score's counts and samples.
  void Add(const StripeScore& other);
  double BiasPx() const;  ///< Mean of err_px (0 without samples).
  double RmsPx() const;   ///< RMS of err_px.
  double P99Px() const;   ///< 99th percentile of |err_px|.
  double RmsMm() const;   ///< RMS of err_mm.
  /// false_detections / detected (0 without detections).
  double FalseRate() const;
  /// missed / truth_valid (0 without valid truth).
  double DropoutRate() const;
};

/// The figures a score is reported by (validate's rows, the benchmark's leaderboard).
struct StripeFigures {
  size_t samples{0};                        ///< Scored (averaged) samples.
  double bias_px{0}, rms_px{0}, p99_px{0};  ///< Row error against the truth.
  double false_rate{0}, dropout_rate{0};    ///< StripeScore::FalseRate, DropoutRate.
  double rms_mm{0};                         ///< 3D error of the triangulated samples.
};

/// The figures of `score`.
StripeFigures FiguresOf(const StripeScore& score);

/// Scores `profile` (one sample per column of camera `cam`) against `truth` (TrueStripe's
/// crossings per column): each detection is paired with the valid crossing, blocks of
/// average_px matched columns are averaged, and each sample is triangulated with `probe` for the
/// 3D error. The truth is assumed straight within a block (a planar target) when averaging.
StripeScore ScoreStripe(const image_proc::StripeProfile& profile,
                        const std::vector<std::vector<TruthCrossing>>& truth,
                        const Probe& probe,
                        int cam,
                        const StripeScoreParams& params);

}  // namespace povscan::cloud
