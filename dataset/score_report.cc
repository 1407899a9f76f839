// WriteProfileScore and WriteCloudScore (dataset/score.h): score.json and score.md.

#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "dataset/score.h"

namespace povscan::dataset {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// `value`, or null when it was measured over no sample (an error of 0 would read as perfect).
json OrNull(double value, size_t samples) { return samples > 0 ? json(value) : json(nullptr); }

// `value` for a Markdown table, or "n/a" when it was measured over no sample.
std::string Cell(double value, size_t samples) {
  std::ostringstream os;
  os << std::setprecision(6);
  if (samples > 0)
    os << value;
  else
    os << "n/a";
  return os.str();
}

json Figures(const cloud::StripeScore& s) {
  const size_t n = s.err_px.size(), mm = s.err_mm.size();
  return {{"truth_valid", s.truth_valid},
          {"detected", s.detected},
          {"false_detections", s.false_detections},
          {"missed", s.missed},
          {"samples", n},
          {"bias_px", OrNull(s.BiasPx(), n)},
          {"rms_px", OrNull(s.RmsPx(), n)},
          {"p99_px", OrNull(s.P99Px(), n)},
          {"rms_mm", OrNull(s.RmsMm(), mm)},
          {"false_rate", OrNull(s.FalseRate(), s.detected)},
          {"dropout_rate", OrNull(s.DropoutRate(), s.truth_valid)}};
}

std::string Row(const std::string& name, size_t columns, const cloud::StripeScore& s) {
  const size_t n = s.err_px.size();
  std::ostringstream os;
  os << "| " << name << " | " << columns << " | " << s.detected << " | " << Cell(s.BiasPx(), n)
     << " | " << Cell(s.RmsPx(), n) << " | " << Cell(s.P99Px(), n) << " | "
     << Cell(s.RmsMm(), s.err_mm.size()) << " | " << Cell(s.FalseRate(), s.detected) << " | "
     << Cell(s.DropoutRate(), s.truth_valid) << " |\n";
  return os.str();
}

// Writes both files under temporary names, then renames them.
void WriteBoth(const fs::path& out, const json& j, const std::string& md) {
  std::error_code ec;
  POVSCAN_THROW_UNLESS(!fs::exists(out, ec) || fs::is_directory(out, ec),
                       "--out",
                       out.string(),
                       " is a file, not a folder for score.json and score.md");
  fs::create_directories(out);
  StagedFile js(out / "score.json"), m(out / "score.md");
  js.Write(j.dump(2) + "\n");
  m.Write(md);
  js.Close();
  m.Close();
}

}  // namespace

void WriteProfileScore(const ProfileScore& s, const fs::path& input, const fs::path& out) {
  json j{{"input", input.string()},
         {"kind", "profiles"},
         {"images", s.images},
         {"columns", s.columns},
         {"all", Figures(s.all)}};
  for (int k = 0; k < kFlagClasses; ++k) {
    json f = Figures(s.by_flag[k]);
    f["columns"] = s.columns_by_flag[k];
    j["by_flag"][FlagClassName(k)] = f;
  }
  const auto& c = s.comparison;
  j["scan"] = {{"truth_valid", c.truth_valid},
               {"detected", c.detected},
               {"matched", c.matched},
               {"false_detections", c.false_detections},
               {"wrong", c.wrong},
               {"missed", c.missed},
               {"rms_px", c.RmsPx()},
               {"bias_px", c.BiasPx()}};
  // Ghost columns and detections; null when the dataset does not say where ghosts are.
  j["scan"]["ghost_columns"] = s.ghosts_known ? json(c.ghost_columns) : json();
  j["scan"]["ghost_detections"] = s.ghosts_known ? json(c.ghost_detections) : json();
  std::ostringstream md;
  md << "# Score of " << input.string() << "\n\n"
     << s.images << " images, " << s.columns << " sensor columns. Metrics of `povscan validate` "
     << "(px: detected minus true row; mm: 3D distance after triangulation with the dataset's "
     << "calibration). Columns by their truth flag (none: no crossing).\n\n"
     << "| columns | n | detected | bias px | RMS px | p99 px | RMS mm | false rate | dropout "
        "rate |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
     << Row("all", s.columns, s.all);
  for (int k = 0; k < kFlagClasses; ++k)
    md << Row(FlagClassName(k), s.columns_by_flag[k], s.by_flag[k]);
  md << "\nAs `povscan scan` reports it: " << c.matched << " matched, " << c.false_detections
     << " false detections, " << c.wrong << " wrong, " << c.missed << " missed of " << c.truth_valid
     << " measurable columns; RMS " << c.RmsPx() << " px, bias " << c.BiasPx() << " px.\n";
  if (!s.ghosts_known)
    md << "\nGhosts: not known (a dataset of schema version 1 has no ghosts.csv).\n";
  else if (c.ghost_columns)
    md << "\nGhosts (the stripe mirrored in a shiny part): " << c.ghost_columns
       << " columns have one; " << c.ghost_detections
       << " false or wrong detections lie within the match distance of one.\n";
  WriteBoth(out, j, md.str());
}

void WriteCloudScore(const CloudScore& s, const fs::path& input, const fs::path& out) {
  const auto& e = s.errors;
  const size_t n = s.points - e.no_surface;  // the points with a true point within reach
  json j{{"input", input.string()},
         {"kind", "cloud"},
         {"points", s.points},
         {"truth_points", s.truth_points},
         {"covered", s.covered},
         {"coverage", s.Coverage()},
         {"coverage_mm", s.params.coverage_mm},
         {"rms_mm", OrNull(e.rms_mm, n)},
         {"mean_mm", OrNull(e.mean_mm, n)},
         {"p95_mm", OrNull(e.p95_mm, n)},
         {"max_mm", OrNull(e.max_mm, n)},
         {"outliers", e.outliers},
         {"no_truth", e.no_surface},
         {"outlier_mm", e.outlier_threshold_mm}};
  std::ostringstream md;
  md << std::setprecision(6) << "# Score of " << input.string() << "\n\n"
     << "| figure | value |\n| --- | --- |\n"
     << "| points | " << s.points << " |\n| points with no true point within reach | "
     << e.no_surface << " |\n| RMS mm | " << Cell(e.rms_mm, n) << " |\n| mean mm | "
     << Cell(e.mean_mm, n) << " |\n| p95 mm | " << Cell(e.p95_mm, n) << " |\n| max mm | "
     << Cell(e.max_mm, n) << " |\n| outliers (> " << e.outlier_threshold_mm
     << " mm or no truth within reach) | " << e.outliers
     << " |\n| coverage (valid true points with a point within " << s.params.coverage_mm
     << " mm) | " << s.Coverage() << " (" << s.covered << " of " << s.truth_points
     << ") |\n\nError: distance to the plane of the nearest valid true "
     << "stripe point (its normal n_W), + outside the part.\n";
  WriteBoth(out, j, md.str());
}

}  // namespace povscan::dataset
