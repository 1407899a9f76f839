#pragma once
// Which files of each job's folder go into its report.html (report/html_report.h draws it): the
// scan's figures, plots, cloud, path and a few sample images with their stripes; the adaptive
// scan's, the strategy comparison's and the validation's. Plus the probe figures the browser
// viewer draws the probe with, shared by the report and the live view.

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pipeline/scan_session.h"
#include "pipeline/scene_config.h"
#include "report/html_report.h"

namespace povscan::pipeline {

/// The viewer's figures of `config`'s probe: {cameras, camera_names, robot, laser: {near_mm,
/// far_mm, width_near_mm, width_far_mm, fan_half_angle_deg}}.
nlohmann::json ViewerInfo(const SceneConfig& config);

/// The laser origin and pass of every frame of `session`.
std::vector<std::array<float, 4>> PathOf(const ScanSession& session);

/// The file the extractor read for image `info` of a scan in `dir`: the sensor image
/// (sensor/*.tif) when a sensor model made one, else the render.
std::filesystem::path ExtractorImage(const std::filesystem::path& dir, const SessionImage& info);

/// Up to `frames` frames of `session` spread over the scan, every camera, with their stripes read
/// back from DIR/profiles.csv (none if it is missing). `label` prefixes each caption.
std::vector<report::SampleImage> SampleImages(const ScanSession& session,
                                              const std::filesystem::path& dir,
                                              int frames,
                                              const std::string& label = "");

/// DIR/report.html of a scan (or a reconstruction) of `config` described by `session`.
void WriteScanHtml(const SceneConfig& config,
                   const ScanSession& session,
                   const std::filesystem::path& dir);

/// DIR/report.html of an adaptive scan: report.json, the height and coverage maps, the merged
/// cloud along `path`, samples from the first pass of each stage (`pass_dirs`, relative to DIR).
void WriteAdaptiveHtml(const SceneConfig& config,
                       const std::filesystem::path& dir,
                       const std::vector<std::array<float, 4>>& path,
                       const std::vector<std::string>& pass_dirs);

/// DIR/report.html of `povscan compare-strategies`: strategies.csv, the coverage maps, the
/// verdicts (`verdicts`), links to every strategy's own report.
void WriteCompareHtml(const SceneConfig& config,
                      const std::filesystem::path& dir,
                      const std::vector<std::string>& strategies,
                      const std::vector<std::string>& verdicts);

}  // namespace povscan::pipeline
