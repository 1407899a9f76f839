#include "report/html_report.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "cloud/ply_io.h"
#include "cloud/scan_files.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "web/assets.h"

namespace povscan::report {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

constexpr size_t kMaxCsvRows = 400;

std::string ReadFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path In(const fs::path& dir, const fs::path& file) {
  return file.is_absolute() ? file : dir / file;
}

bool Exists(const fs::path& file) {
  std::error_code ec;
  return !file.empty() && fs::is_regular_file(file, ec);
}

bool IsScalar(const Json& v) { return !v.is_object() && !v.is_array(); }

bool IsScalarArray(const Json& v) {
  if (!v.is_array()) return false;
  for (const auto& x : v)
    if (!IsScalar(x) && !IsScalarArray(x)) return false;
  return true;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// A cell's text and whether it is a number.
std::pair<std::string, bool> Cell(const Json& v) {
  if (v.is_string()) return {HtmlEscape(v.get<std::string>()), false};
  if (v.is_boolean()) return {v.get<bool>() ? "yes" : "no", false};
  if (v.is_number_integer() || v.is_number_unsigned()) return {v.dump(), true};
  if (v.is_number_float()) return {Number(v.get<double>()), true};
  if (v.is_null()) return {"-", false};
  if (IsScalarArray(v)) {
    std::string s;
    for (const auto& x : v)
      s += (s.empty() ? "" : ", ") + (x.is_array() ? HtmlEscape(x.dump()) : Cell(x).first);
    return {s, false};
  }
  return {HtmlEscape(v.dump()), false};
}

std::string Td(const Json& v) {
  const auto [text, num] = Cell(v);
  return num ? "<td class=\"num\">" + text + "</td>" : "<td>" + text + "</td>";
}

// key -> value rows of an object, nested objects' keys dotted.
void Flatten(const std::string& prefix,
             const Json& obj,
             std::vector<std::pair<std::string, Json>>* rows) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    if (it.value().is_object())
      Flatten(prefix + it.key() + ".", it.value(), rows);
    else
      rows->emplace_back(prefix + it.key(), it.value());
  }
}

std::string KeyValueTable(const std::vector<std::pair<std::string, Json>>& rows) {
  std::string h = "<table class=\"figures\">\n";
  for (const auto& [k, v] : rows) h += "<tr><th>" + HtmlEscape(k) + "</th>" + Td(v) + "</tr>\n";
  return h + "</table>\n";
}

std::string RowsTable(const Json& array) {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, Json>> rows;
  for (const auto& item : array) {
    std::vector<std::pair<std::string, Json>> flat;
    if (item.is_object())
      Flatten("", item, &flat);
    else
      flat.emplace_back("value", item);
    std::map<std::string, Json> row;
    for (auto& [k, v] : flat) {
      if (std::find(columns.begin(), columns.end(), k) == columns.end()) columns.push_back(k);
      row[k] = v;
    }
    rows.push_back(std::move(row));
  }
  std::string h = "<table class=\"figures\">\n<tr>";
  for (const auto& c : columns) h += "<th>" + HtmlEscape(c) + "</th>";
  h += "</tr>\n";
  for (const auto& r : rows) {
    h += "<tr>";
    for (const auto& c : columns) h += r.count(c) ? Td(r.at(c)) : "<td></td>";
    h += "</tr>\n";
  }
  return h + "</table>\n";
}

std::string Figure(const fs::path& png) {
  return "<figure><img alt=\"" + HtmlEscape(png.filename().string()) +
         "\" src=\"data:image/png;base64," + web::Base64(ReadFile(png)) + "\"><figcaption>" +
         HtmlEscape(png.filename().string()) + "</figcaption></figure>\n";
}

std::string Script(std::string_view name) {
  return "<script>/* " + std::string(name) + " */\n" +
         web::ScriptSafeJs(std::string(web::AssetData(name))) + "\n</script>\n";
}

// The cloud's records and how they were decimated, into `data`.
std::string CloudSection(const ReportInput& in, Json* data) {
  const fs::path ply = In(in.dir, in.cloud);
  if (in.cloud.empty() || !Exists(ply)) return "";
  // Read decimated: the cloud of a long scan never sits in memory whole.
  size_t total = 0, stride = 1;
  const cloud::PointCloud cloud = cloud::ReadPlyEvery(ply, in.max_points, &total, &stride);
  const fs::path err_file = In(in.dir, in.point_errors);
  std::vector<float> errors = in.point_errors.empty() || !Exists(err_file) ||
                                      fs::file_size(err_file) != total * sizeof(float)
                                  ? std::vector<float>{}
                                  : cloud::ReadPointErrors(err_file, stride);
  if (errors.size() != cloud.size()) errors.clear();
  const auto records =
      web::DecimatedRecords(cloud, errors, std::max<size_t>(1, cloud.size()), nullptr);
  (*data)["points"] = web::Base64(std::string_view(reinterpret_cast<const char*>(records.data()),
                                                   records.size() * sizeof(web::PointRecord)));
  (*data)["total"] = total;
  (*data)["shown"] = records.size();
  (*data)["stride"] = stride;
  std::ostringstream h;
  h << "<h2>Point cloud</h2>\n<p>" << records.size() << " of " << total << " points of "
    << HtmlEscape(in.cloud.filename().string())
    << (stride > 1 ? " (every " + std::to_string(stride) + "th)" : "")
    << "; drag to turn, scroll to zoom, right-drag to pan. "
    << (errors.empty() ? "No point errors (scanned without the truth)." : "")
    << "</p>\n<div id=\"cloud\" class=\"cloud\"></div>\n<div class=\"toolbar\"><label>colour "
       "<select id=\"colour-mode\"><option value=\"height\">height</option><option "
       "value=\"error\">error against the truth</option><option "
       "value=\"camera\">camera</option></select></label> <button id=\"fit\" type=\"button\">fit "
       "view</button> <span id=\"legend\" class=\"legend\"></span></div>\n";
  return h.str();
}

std::string SamplesSection(const ReportInput& in, Json* data) {
  Json samples = Json::array();
  for (const auto& s : in.samples) {
    const fs::path image = In(in.dir, s.image);
    if (!Exists(image)) continue;
    const int r0 = s.profile.first_row, r1 = s.profile.last_row;
    const auto png = web::DisplayPng(image, r0, r1);
    samples.push_back(
        {{"label", s.label},
         {"image",
          "data:image/png;base64," +
              web::Base64(std::string_view(reinterpret_cast<const char*>(png.data()), png.size()))},
         {"profile", s.profile.ToJson()}});
  }
  if (samples.empty()) return "";
  (*data)["samples"] = samples;
  return "<h2>Sample images</h2>\n<p>Each image as the extractor saw it (rows of the window of "
         "interest) with the extracted stripe in red; below it the true stripe per column "
         "(green where the camera can measure it).</p>\n<div id=\"samples\" "
         "class=\"samples\"></div>\n";
}

std::string NotesHtml(const std::vector<std::string>& notes) {
  std::string h = "<h2>Notes</h2>\n<ul class=\"notes\">\n";
  if (notes.empty()) h += "<li>none: the configuration delivers what it asks for</li>\n";
  for (const auto& n : notes) h += "<li>" + HtmlEscape(n) + "</li>\n";
  return h + "</ul>\n";
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string FiguresHtml(const Json& figures) {
  std::vector<std::pair<std::string, Json>> top;
  std::string sections;
  for (auto it = figures.begin(); it != figures.end(); ++it) {
    const Json& v = it.value();
    if (it.key() == "notes") continue;
    if (IsScalar(v) || IsScalarArray(v)) {
      top.emplace_back(it.key(), v);
    } else if (v.is_object()) {
      std::vector<std::pair<std::string, Json>> rows;
      Flatten("", v, &rows);
      sections += "<div><h3>" + HtmlEscape(it.key()) + "</h3>\n" + KeyValueTable(rows) + "</div>\n";
    } else if (!v.empty()) {
      sections += "<div><h3>" + HtmlEscape(it.key()) + "</h3>\n" + RowsTable(v) + "</div>\n";
    }
  }
  // Small tables side by side; the top-level figures first.
  return "<div class=\"tiles\">\n" +
         (top.empty() ? "" : "<div><h3>figures</h3>\n" + KeyValueTable(top) + "</div>\n") +
         sections + "</div>\n";
}

std::string CsvTableHtml(const fs::path& csv) {
  std::istringstream in(ReadFile(csv));
  std::string line, h = "<table class=\"figures\">\n";
  size_t rows = 0, total = 0;
  for (bool header = true; std::getline(in, line); header = false) {
    if (line.empty()) continue;
    if (!header && ++total > kMaxCsvRows) continue;
    h += "<tr>";
    std::stringstream cells(line);
    for (std::string c; std::getline(cells, c, ',');) {
      char* end = nullptr;
      std::strtod(c.c_str(), &end);
      const bool num = !c.empty() && end && *end == '\0';
      h += header ? "<th>" + HtmlEscape(c) + "</th>"
                  : (num ? "<td class=\"num\">" : "<td>") + HtmlEscape(c) + "</td>";
    }
    h += "</tr>\n";
    rows += !header;
  }
  h += "</table>\n";
  if (total > rows)
    h += "<p>First " + std::to_string(rows) + " of " + std::to_string(total) + " rows; all in " +
         HtmlEscape(csv.filename().string()) + ".</p>\n";
  return h;
}

// The figures file as tables, its notes into `notes`.
std::string FiguresSection(const ReportInput& in, std::vector<std::string>* notes) {
  const fs::path file = In(in.dir, in.figures);
  if (in.figures.empty() || !Exists(file)) return "";
  Json j;
  try {
    j = Json::parse(ReadFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string(), Str("not JSON: ", e.what()));
  }
  if (j.contains("notes") && j["notes"].is_array())
    for (const auto& n : j["notes"])
      if (n.is_string()) notes->push_back(n.get<std::string>());
  return "<h2>Figures (" + HtmlEscape(in.figures.filename().string()) + ")</h2>\n" + FiguresHtml(j);
}

fs::path WriteHtmlReport(const ReportInput& in) {
  Json data;
  data["info"] = in.info;
  Json path = Json::array();
  for (const auto& p : in.path) path.push_back({p[0], p[1], p[2], p[3]});
  data["path"] = path;
  std::vector<std::string> notes;
  const std::string figures = FiguresSection(in, &notes);
  notes.insert(notes.end(), in.notes.begin(), in.notes.end());
  std::string body =
      "<h1>" + HtmlEscape(in.title) + "</h1>\n<p>" + HtmlEscape(in.summary) + "</p>\n";
  // What a reader looks at first: the notes, the cloud, the plots, the images; then every figure.
  body += NotesHtml(notes);
  body += CloudSection(in, &data);
  std::string plots;
  for (const auto& p : in.plots)
    if (Exists(In(in.dir, p))) plots += Figure(In(in.dir, p));
  if (!plots.empty()) body += "<h2>Plots</h2>\n<div class=\"plots\">\n" + plots + "</div>\n";
  body += SamplesSection(in, &data);
  body += figures;
  for (const auto& t : in.tables)
    if (Exists(In(in.dir, t)))
      body += "<h2>" + HtmlEscape(t.filename().string()) + "</h2>\n" + CsvTableHtml(In(in.dir, t));
  if (!in.links.empty()) {
    body += "<h2>Reports of the parts</h2>\n<ul>\n";
    for (const auto& [text, href] : in.links)
      body += "<li><a href=\"" + HtmlEscape(href) + "\">" + HtmlEscape(text) + "</a></li>\n";
    body += "</ul>\n";
  }
  std::string html =
      "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
      HtmlEscape(in.title) + "</title>\n<style>\n" + std::string(web::AssetData("viewer.css")) +
      "</style>\n</head>\n<body class=\"report\">\n" + body;
  html += Script("three.min.js") + Script("OrbitControls.js") + Script("viewer.js");
  html += "<script id=\"povscan-data\" type=\"application/json\">" +
          web::ScriptSafeJson(data.dump()) +
          "</script>\n<script>povscan.startReport(JSON.parse(document.getElementById("
          "'povscan-data').textContent));</script>\n</body>\n</html>\n";
  const fs::path out = in.dir / "report.html";
  WriteFileAtomically(out, html);
  return out;
}

}  // namespace povscan::report
