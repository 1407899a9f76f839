#pragma once
// Coverage against the ground truth, and redundant-point removal.
//
// The surface is sampled uniformly in XY over the scan region by vertical rays: the samples are
// the 2.5D surface z = f(x, y) that the paper's moulds are (vertical walls have no area seen from
// above and are not sampled). A sample is *scannable* if some admissible probe pose could measure
// it at all: the laser origin at the standoff from the sample, in a laser plane across either pass
// direction (x or y), tilted within +-max_tilt about the pass direction, with
//   - the laser's segment from O to the sample clear of the part,
//   - the incidence angle between the laser ray and the surface normal below max_incidence,
//   - at least one camera centre of that pose with a clear segment to the sample, in front of it.
// Coverage is the fraction of scannable samples that have a reconstructed point within
// `tolerance_mm` (default 0.3 mm).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "cloud/point_cloud.h"
#include "core/probe.h"
#include "core/ray_caster.h"
#include "core/work_limits.h"
#include "core/yaml_reader.h"

namespace povscan::planner {

/// How coverage is measured (`coverage:` in a scene file).
struct CoverageParams {
  double sample_step_mm{0.5};    ///< XY spacing of the surface samples.
  double tolerance_mm{0.3};      ///< A sample is covered by a point this close (at most 10).
  double max_tilt_deg{30};       ///< Admissible probe tilt about the pass direction.
  double tilt_step_deg{5};       ///< Tilts tried when deciding scannability.
  double max_incidence_deg{80};  ///< Steeper laser incidence is not measurable.
};

/// Loads `coverage:` (unknown keys are errors).
CoverageParams LoadCoverageParams(const YamlNode& node);

/// One sample of the true surface.
struct SurfaceSample {
  Eigen::Vector3d p;  ///< On the surface, table frame, mm.
  Eigen::Vector3d n;  ///< Outward normal.
  bool scannable{false};
  bool covered{false};
};

/// The samples over [region_min, region_max], scannability decided for `probe` at `standoff_mm`.
/// The sample count and the rays the scannability tests cast are checked against `budget` first
/// (keys coverage.sample_step_mm, coverage.tilt_step_deg, coverage.max_tilt_deg, scan.region).
std::vector<SurfaceSample> SampleScannableSurface(const RayCaster& truth,
                                                  const Probe& probe,
                                                  const Eigen::Vector2d& region_min,
                                                  const Eigen::Vector2d& region_max,
                                                  double standoff_mm,
                                                  const CoverageParams& params,
                                                  const WorkBudget& budget = {});

/// The size of SampleScannableSurface: its samples and (at most) the rays it casts.
struct CoverageSize {
  double samples{0}, ray_casts{0};
};
/// Throws Error (CheckWork) if SampleScannableSurface's predicted samples or rays exceed `budget`.
void CheckCoverageSize(const Eigen::Vector2d& region_min,
                       const Eigen::Vector2d& region_max,
                       const CoverageParams& params,
                       int cameras,
                       const WorkBudget& budget);

/// Predicts SampleScannableSurface's size for a probe of `cameras` cameras.
CoverageSize PredictCoverageSize(const Eigen::Vector2d& region_min,
                                 const Eigen::Vector2d& region_max,
                                 const CoverageParams& params,
                                 int cameras);

/// Coverage figures.
struct CoverageResult {
  size_t samples{0}, scannable{0}, covered{0};  ///< Counts (covered: scannable ones only).
  size_t covered_unscannable{0};  ///< Samples measured although judged unscannable (should be 0).
  /// covered / scannable.
  double Fraction() const { return scannable ? static_cast<double>(covered) / scannable : 0; }
};

/// Coverage measured as points arrive: the samples are indexed once, and every point added marks
/// the samples within `tolerance_mm` of it. Memory is that of the samples, not of the cloud.
class CoverageAccumulator {
 public:
  /// Takes the samples (their `covered` flags are reset).
  CoverageAccumulator(std::vector<SurfaceSample> samples, double tolerance_mm);
  /// Marks the samples within the tolerance of each point.
  void Add(const cloud::PointCloud& points);
  /// The counts so far.
  CoverageResult Result() const;
  /// The samples, with `covered` set by the points added so far.
  const std::vector<SurfaceSample>& samples() const { return samples_; }

 private:
  struct Index;
  std::vector<SurfaceSample> samples_;
  double tolerance_mm_;
  std::shared_ptr<const Index> index_;
};

/// Marks every sample with a point of `cloud` within `tolerance_mm` as covered; counts them.
CoverageResult MeasureCoverage(const cloud::PointCloud& cloud,
                               double tolerance_mm,
                               std::vector<SurfaceSample>* samples);

/// A top view of the samples as PNG bytes (plot/map_plot.h): covered green, scannable but missed
/// red, unscannable grey; axes in mm, a legend with the counts, the coverage in the title.
std::vector<uint8_t> CoverageMapPng(const std::vector<SurfaceSample>& samples, double step_mm);

/// CoverageMapPng written to `png`. Throws Error for no samples or a file it cannot write.
void WriteCoverageMap(const std::vector<SurfaceSample>& samples,
                      double step_mm,
                      const std::filesystem::path& png);

/// Keeps one point per `cell_mm` cube: the one from the view with the smallest expected error
/// (cloud/view_error.h: range through mm per sensor row, stripe peak, and the incidence between
/// the laser ray from `laser_origin[frame]` and the local normal, the smallest principal axis of
/// the points in the cell and its 26 neighbours), never by order of arrival: equal errors are
/// broken by position. Returns the number of points removed.
size_t RemoveRedundant(double cell_mm,
                       const Probe& probe,
                       const std::vector<Eigen::Vector3d>& laser_origin,
                       cloud::PointCloud* cloud);

}  // namespace povscan::planner
