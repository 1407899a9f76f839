#pragma once
// povscan validate: stripe extractors against the exact ground truth, image by image, over a sweep
// of conditions (noise, stripe width, surface slope, albedo, skew of the stripe against the pixel
// grid, averaging length along the stripe). Renders a flat (or curved) target with the real
// povray binary once per geometric condition; noise and averaging reuse the renders.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cloud/stripe_score.h"
#include "core/work_limits.h"
#include "core/yaml_reader.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::pipeline {

/// One condition of the sweep.
struct ValidateCondition {
  std::string noise{"none"};    ///< Sensor preset: none | low | industrial_cmos | high.
  double stripe_sigma_mm{0.2};  ///< Laser sheet thickness (Gaussian sigma).
  double slope_deg{0};          ///< Surface tilt about the laser line (x_P).
  double albedo{0.6};           ///< Lambertian reflectance.
  double skew_deg{0};           ///< Angle of the stripe against the sensor rows in the image.
  int average_px{1};            ///< Columns averaged by a straight-line fit (1 = none).
};

/// One result row: an extractor under a condition, with validate's figures.
struct ValidateRow : cloud::StripeFigures {
  std::string extractor;        ///< image_proc::ExtractorName.
  ValidateCondition condition;  ///< What was rendered and how it was scored.
};

/// How a sweep runs besides its file.
struct ValidateOptions {
  bool progress{false};  ///< Progress on stderr.
  WorkLimits limits;     ///< A sweep of more extractions than this is refused before it renders.
  /// Extractors scored after the file's (e.g. plug-ins from --extractor).
  std::vector<image_proc::ExtractorChoice> extra_extractors;
  /// If set, these instead of the file's `extractors` (povscan benchmark's suite).
  std::optional<std::vector<image_proc::ExtractorChoice>> extractors;
  /// If set, the images the sweep used are listed here (paths relative to the output folder).
  std::vector<std::string>* renders{nullptr};
};
/// Runs the sweep in the `validate:` file with its extractors and `options`; writes
/// DIR/validation.csv, validation.md and plots.
std::vector<ValidateRow> RunValidation(const std::filesystem::path& config,
                                       const std::filesystem::path& dir,
                                       const ValidateOptions& options = {});

}  // namespace povscan::pipeline
