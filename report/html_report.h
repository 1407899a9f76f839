#pragma once
// The self-contained HTML report every job writes (DIR/report.html): one file that opens from
// file:// with no server and no network. It reads what the job wrote and inlines all of it: the
// figures of report.json as tables, CSV tables, the PNG plots, a decimated interactive cloud
// (three.js and the viewer, web/, inlined), sample images with their stripes, and the notes.
// It sits below pipeline/, which calls it at the end of every job.

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "web/page_data.h"

namespace povscan::report {

/// One image shown with its stripe.
struct SampleImage {
  std::string label;            ///< "frame 166, camera 0".
  std::filesystem::path image;  ///< The render (or the sensor image the extractor saw).
  web::ImageProfile profile;    ///< Its extracted stripe and the truth.
};

/// What a report shows. Files that do not exist are skipped, not errors (a scan without the
/// truth has no coverage map).
struct ReportInput {
  std::filesystem::path dir;                  ///< The job's folder; report.html goes here.
  std::string title;                          ///< "povscan scan: step_block".
  std::string summary;                        ///< A line under the title (the config, ...).
  std::filesystem::path figures;              ///< A JSON file shown as tables (report.json).
  std::vector<std::filesystem::path> tables;  ///< CSV files shown as tables.
  std::vector<std::filesystem::path> plots;   ///< PNG figures, inlined.
  std::filesystem::path cloud;                ///< A PLY (cloud/ply_io.h) to show in 3D.
  std::filesystem::path point_errors;         ///< Its point_errors.f32 (error colouring).
  std::vector<std::array<float, 4>> path;     ///< The probe's path: laser origin and pass.
  std::vector<SampleImage> samples;           ///< Images with stripes.
  std::vector<std::pair<std::string, std::string>> links;  ///< (text, relative href).
  std::vector<std::string> notes;                          ///< Added to report.json's `notes`.
  nlohmann::json info;       ///< The viewer's probe figures (laser, cameras).
  size_t max_points{60000};  ///< Points in the interactive cloud at most.
};

/// Writes DIR/report.html (atomically); returns its path. Throws Error naming a file it cannot
/// read or write.
std::filesystem::path WriteHtmlReport(const ReportInput& input);

/// `text` with &, <, >, " and ' escaped for HTML.
std::string HtmlEscape(const std::string& text);

/// The figures of a report.json as HTML tables: top-level values in one table, every object in
/// a table of its own (nested keys dotted), every array of objects as rows; `notes` left out.
std::string FiguresHtml(const nlohmann::ordered_json& figures);

/// A CSV file as an HTML table (first row the header; numeric cells right-aligned).
std::string CsvTableHtml(const std::filesystem::path& csv);

}  // namespace povscan::report
