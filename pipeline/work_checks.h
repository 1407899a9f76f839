#pragma once
// The pipeline's part of bounded work (core/work_limits.h): the sizes only the jobs know, checked
// before the work is spent. The planners check their own plans (robot/scan_size.h,
// planner/adaptive_size.h, planner/coverage.h, planner/scan_setup.h's RegionHeights); these add
// the images a render job asks for and the whole of compare-strategies, against `scan.budget`.

#include <optional>
#include <string>
#include <vector>

#include "pipeline/scene_config.h"

namespace povscan::pipeline {

/// Throws Error if rendering `frames` laser frames (every camera) and `overviews` overview
/// pictures exceeds the render limit, naming overview.every or the key that drives the frames.
void CheckRenderSize(const SceneConfig& config, double frames, double overviews);

/// Throws Error if measuring the coverage of a scan of `config` (its surface samples and the rays
/// that judge them) would exceed the limits: run before rendering what it will measure.
void CheckCoverageWork(const SceneConfig& config);

/// Throws Error if any of compare-strategies' rasters or its spiral (`scans`, the config's scan
/// changed) is too large, all of them together would render more images than the limit, or the
/// adaptive strategy or the coverage measure is too large; run before the first one renders.
void CheckCompareSize(const SceneConfig& config, const std::vector<robot::ScanParams>& scans);

}  // namespace povscan::pipeline
