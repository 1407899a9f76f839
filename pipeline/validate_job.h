#pragma once
// povscan validate: stripe extractors against the exact ground truth, image by image, over a sweep
// of conditions (noise, stripe width, surface slope, albedo, skew of the stripe against the pixel
// grid, averaging length along the stripe). Renders a flat (or curved) target with the real
// povray binary once per geometric condition; noise and averaging reuse the renders.

#include <filesystem>
#include <string>
#include <vector>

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

/// One result row: an extractor under a condition.
struct ValidateRow {
  std::string extractor;
  ValidateCondition condition;
  size_t samples{0};
  double bias_px{0}, rms_px{0}, p99_px{0};
  double false_rate{0}, dropout_rate{0};
  double rms_mm{0};
};

/// Runs the sweep in the `validate:` file with its extractors and `extra_extractors` (e.g.
/// plug-ins from --extractor); writes DIR/validation.csv, validation.md and plots. A sweep of
/// more stripe extractions than `limits` allows is refused before anything renders.
std::vector<ValidateRow> RunValidation(
    const std::filesystem::path& config,
    const std::filesystem::path& dir,
    bool progress,
    const WorkLimits& limits = {},
    const std::vector<image_proc::ExtractorChoice>& extra_extractors = {});

}  // namespace povscan::pipeline
