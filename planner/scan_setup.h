#pragma once
// What a scan needs to know before it is planned in detail: the heights of the surface in its
// region, the window of interest those heights need on the sensor and the frame rate that window
// allows, and what the configuration cannot deliver (surface out of range, profiles too sparse).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/probe.h"
#include "core/ray_caster.h"
#include "core/work_limits.h"
#include "planner/adaptive.h"
#include "planner/coverage.h"
#include "planner/pass_window.h"
#include "robot/scan_path.h"

namespace povscan::planner {

/// The window a scan at `standoff_mm` above surface heights [z_low, z_top] needs (1 mm spare).
SensorWindow WindowForHeights(const Probe& probe, double standoff_mm, double z_top, double z_low);

/// Highest and lowest surface seen from above inside the region (a grid of vertical rays at most
/// 1 mm apart). Throws Error(source, ...) if the region holds no part, and (key scan.region)
/// before casting a ray if the grid has more rays than `budget` allows grid cells.
std::array<double, 2> RegionHeights(const RayCaster& truth,
                                    const Eigen::AlignedBox3d& part_bounds,
                                    const Eigen::Vector2d& region_min,
                                    const Eigen::Vector2d& region_max,
                                    const std::string& source,
                                    const WorkBudget& budget = {});

/// What a scan over surface heights [z_low, z_top] cannot deliver as configured, one sentence
/// each (empty: nothing): surface beyond the probe's far range at the standoff, or profiles and
/// line samples too far apart for the coverage tolerance (for an adaptive scan: stage 2's).
std::vector<std::string> ScanNotes(const Probe& probe,
                                   const robot::ScanParams& scan,
                                   const AdaptiveParams& adaptive,
                                   const CoverageParams& coverage,
                                   double z_top,
                                   double z_low);

}  // namespace povscan::planner
