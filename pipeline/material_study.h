#pragma once
// povscan material-study: every stripe extractor, with and without the robust reconstruction,
// against the surface's specular strength, roughness and mirror reflection and the angle of a
// wall beside the lit floor (issue #14 section 3, docs/material_study.md). Each condition is a
// short scan of a core/corner_target.h corner in that material, rendered once with the real
// povray binary (DIR/conditions/NAME holds its scene file, so that `povscan scan` repeats it);
// every extractor and robust setting then reconstructs the same images, scored against the
// exact truth.
//
// Output: DIR/material_study.csv (one row per condition, extractor and robust setting),
// DIR/material_study.md (tables per swept axis),
// DIR/study_{false_rate,dropout_rate,rms_mm}_vs_AXIS.png.

#include <filesystem>
#include <string>
#include <vector>

#include "core/work_limits.h"
#include "image_proc/stripe_extractor.h"

namespace povscan::pipeline {

/// One condition: the corner's material and its wall angle.
struct MaterialCondition {
  double albedo{0.25};        ///< Lambertian reflectance.
  double specular{0.6};       ///< Highlight strength (POV-Ray `specular`).
  double roughness{0.02};     ///< Highlight roughness, (0, 1].
  double metal_colour{0.8};   ///< The highlight's tint at normal incidence, (0, 1].
  double reflection{0.6};     ///< Mirror reflectance: what makes ghost stripes.
  double wall_angle_deg{90};  ///< Between floor and wall (90: vertical; less: a draft).
};

/// The study's figures for one condition, extractor and robust setting, from the scan's
/// comparison with the truth (cloud::StripeComparison, cloud::ErrorStats).
struct MaterialStudyRow {
  std::string axis;  ///< The swept axis this condition belongs to ("base" for the base).
  std::string name;  ///< The condition's folder under DIR/conditions.
  MaterialCondition condition;
  std::string extractor;   ///< image_proc::ExtractorName.
  bool robust{false};      ///< The robust reconstruction (docs/robust.md) on.
  size_t truth_valid{0};   ///< Columns with a valid true crossing, both cameras, every frame.
  size_t detected{0};      ///< Columns with a stripe kept.
  double false_rate{0};    ///< (false + wrong detections) / detected: none within 2 px of a valid
                           ///< crossing (validate's false_rate).
  double ghost_rate{0};    ///< Detections within 2 px of an expected ghost / detected.
  double dropout_rate{0};  ///< Valid crossings without a detection / truth_valid.
  size_t points{0};        ///< Points in the cloud.
  double rms_mm{0};        ///< Point error against the truth, RMS over the points kept.
  double p95_mm{0};        ///< Its 95th percentile.
  size_t outliers{0};      ///< Points further than 0.5 mm from the truth.
  double precision{0}, recall{0};  ///< The robust filter's (NaN without rejections; plain: NaN).
  size_t saturated{0};  ///< Robust: points rejected for too many clipped samples at the peak.
};

/// How a study runs besides its file.
struct MaterialStudyOptions {
  bool progress{false};  ///< One line per condition on stderr.
  int processes{2};      ///< povray processes at once.
  WorkLimits limits;     ///< A study of more renders or extractions is refused before it renders.
  /// Extractors scored after the file's (e.g. plug-ins from --extractor).
  std::vector<image_proc::ExtractorChoice> extra_extractors;
};

/// Runs the study in the `material_study:` file; writes the files above into `dir`. Throws Error
/// naming file:line:key for a bad file and before rendering for a study beyond the limits.
std::vector<MaterialStudyRow> RunMaterialStudy(const std::filesystem::path& config,
                                               const std::filesystem::path& dir,
                                               const MaterialStudyOptions& options = {});

}  // namespace povscan::pipeline
