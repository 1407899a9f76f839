#pragma once
// The entry points behind `povscan scan`: the scene's scan.pattern decides which job runs, so
// that the command line never does.

#include <filesystem>
#include <optional>
#include <string>

#include "pipeline/adaptive_job.h"
#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// What `povscan scan` did: a raster or spiral scan, or an adaptive one.
struct ScanOutcome {
  std::optional<ScanSummary> scan;          ///< Raster or spiral.
  std::optional<AdaptiveSummary> adaptive;  ///< Adaptive.
  /// The lines for the terminal, ending with where the cloud and report went.
  std::string BriefReport(const std::filesystem::path& dir) const;
};

/// Scans `config` into `dir`: RunScan for raster and spiral, RunAdaptiveScan for adaptive.
ScanOutcome Scan(const SceneConfig& config,
                 const std::filesystem::path& dir,
                 const ScanOptions& options);

/// The terminal lines for a render: images rendered and reused, clearance, overview pictures.
std::string RenderBrief(const RenderSummary& render, const std::filesystem::path& dir);

}  // namespace povscan::pipeline
