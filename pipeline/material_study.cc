#include "pipeline/material_study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "core/corner_target.h"
#include "core/error.h"
#include "core/stl_io.h"
#include "core/yaml_reader.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_quality.h"
#include "pipeline/files.h"
#include "pipeline/scan_job.h"
#include "plot/line_plot.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kAxes = {
    "albedo", "specular", "roughness", "metal_colour", "reflection", "wall_angle_deg"};

struct Spec {
  fs::path file;
  fs::path probe;  // absolute
  std::string noise{"industrial_cmos"};
  CornerTarget target;
  double standoff_mm{150};  // from the laser origin to the floor
  int frames{8};            // laser frames per condition, 1 mm apart
  MaterialCondition base;
  std::map<std::string, std::vector<std::string>> sweeps;  // axis -> values (as text)
  std::vector<image_proc::ExtractorChoice> extractors;
  std::vector<bool> robust{false, true};
  KeySources sources;
};

// Sets `axis` of *c from `v`, with ReadMaterial's ranges (core/scene.cc) and the corner's.
void SetAxis(MaterialCondition* c, const std::string& axis, const YamlNode& v) {
  const double x = v.AsDouble();
  const std::map<std::string, std::pair<double*, NumberRange>> fields = {
      {"albedo", {&c->albedo, Between(0, 1)}},
      {"specular", {&c->specular, Between(0, 100)}},
      {"roughness", {&c->roughness, {0, 1, false, true}}},
      {"metal_colour", {&c->metal_colour, {0, 1, false, true}}},
      {"reflection", {&c->reflection, Between(0, 1)}},
      {"wall_angle_deg", {&c->wall_angle_deg, Between(20, 160)}}};
  const auto it = fields.find(axis);
  POVSCAN_THROW_UNLESS(it != fields.end(),
                       v.Source(),
                       "unknown axis '",
                       axis,
                       "'; expected albedo, specular, roughness, metal_colour, reflection or "
                       "wall_angle_deg");
  CheckRange(v, x, it->second.second);
  *it->second.first = x;
}

MaterialCondition With(MaterialCondition c, const std::string& axis, const std::string& value) {
  SetAxis(&c, axis, LoadYamlString(value));
  return c;
}

void LoadTarget(const YamlNode& node, CornerTarget* t) {
  YamlMap m(node);
  m.Get("wall_height_mm", &t->wall_height_mm, Positive());
  m.Get("foot_x_mm", &t->foot_x_mm);
  m.Get("half_width_mm", &t->half_width_mm, Positive());
  m.Get("half_length_mm", &t->half_length_mm, Positive());
  m.Get("wall_thickness_mm", &t->wall_thickness_mm, Positive());
  m.Finish();
  t->Check(node.Source());
}

void LoadAxes(YamlMap* m, Spec* s) {
  if (auto b = m->Maybe("base")) {
    YamlMap bm(*b);
    for (const auto& axis : kAxes)
      if (auto n = bm.Maybe(axis)) SetAxis(&s->base, axis, *n);
    bm.Finish();
  }
  if (auto sw = m->Maybe("sweeps")) {
    YamlMap sm(*sw);
    for (const auto& axis : kAxes)
      if (auto n = sm.Maybe(axis))
        for (const YamlNode& e : n->Elements()) {
          MaterialCondition probe_c;
          SetAxis(&probe_c, axis, e);  // checks the value
          s->sweeps[axis].push_back(e.AsString());
        }
    sm.Finish();
  }
}

void LoadChoices(YamlMap* m, Spec* s) {
  if (auto e = m->Maybe("extractors")) {
    for (const YamlNode& n : e->Elements())
      s->extractors.push_back(
          image_proc::ParseExtractor(n.AsString(), n.Source(), s->file.parent_path()));
    POVSCAN_THROW_UNLESS(!s->extractors.empty(), e->Source(), "extractors lists none");
  } else {
    for (auto method : image_proc::AllMethods()) s->extractors.push_back({method, ""});
  }
  if (auto r = m->Maybe("robust")) {
    s->robust.clear();
    for (const YamlNode& n : r->Elements()) s->robust.push_back(n.AsBool());
    POVSCAN_THROW_UNLESS(!s->robust.empty(), r->Source(), "robust lists no setting");
  }
}

// The corner with the base's wall angle and with each swept one must stand on its plate
// (CornerTarget::Check), before anything renders: refused naming the angle's place in the file.
void CheckWallAngles(const YamlNode& v, const Spec& s) {
  CornerTarget t = s.target;
  t.wall_angle_deg = s.base.wall_angle_deg;
  const YamlNode base = v.Child("base");
  t.Check(base.Defined() && base.Child("wall_angle_deg").Defined()
              ? base.Child("wall_angle_deg").Source()
              : v.Source() + " (the base's wall_angle_deg)");
  const auto swept = s.sweeps.find("wall_angle_deg");
  if (swept == s.sweeps.end()) return;
  for (const YamlNode& n : v.Child("sweeps").Child("wall_angle_deg").Elements()) {
    t.wall_angle_deg = n.AsDouble();
    t.Check(n.Source());
  }
}

Spec LoadSpec(const fs::path& file) {
  Spec s;
  s.file = fs::absolute(file);
  const YamlNode root = LoadYamlFile(s.file);
  YamlMap top(root);
  const YamlNode v = top.Need("material_study");
  top.Finish();
  YamlMap m(v);
  s.probe = fs::absolute(m.Need("probe").AsPath());
  POVSCAN_THROW_UNLESS(fs::is_regular_file(s.probe),
                       v.Child("probe").Source(),
                       "no such probe file: ",
                       s.probe.string());
  m.Get("noise", &s.noise);
  image_proc::SensorPreset(s.noise, v.Child("noise").Source());  // checks the name
  if (auto t = m.Maybe("target")) LoadTarget(*t, &s.target);
  m.Get("standoff_mm", &s.standoff_mm, Positive());
  m.Get("frames", &s.frames, Between(1, 1000));
  LoadAxes(&m, &s);
  LoadChoices(&m, &s);
  m.Finish();
  s.sources = KeySources(root);
  CheckWallAngles(v, s);
  return s;
}

// A condition of the study and the folder it renders into.
struct Condition {
  std::string axis, name;
  MaterialCondition c;
};

bool Same(const MaterialCondition& a, const MaterialCondition& b) {
  return a.albedo == b.albedo && a.specular == b.specular && a.roughness == b.roughness &&
         a.metal_colour == b.metal_colour && a.reflection == b.reflection &&
         a.wall_angle_deg == b.wall_angle_deg;
}

// The base, then every swept value of every axis (one axis at a time from the base); a value
// equal to the base's is the base's row again, rendered once.
std::vector<Condition> Conditions(const Spec& s) {
  std::vector<Condition> out = {{"base", "base", s.base}};
  for (const auto& [axis, values] : s.sweeps)
    for (const auto& v : values) {
      const MaterialCondition c = With(s.base, axis, v);
      const bool seen =
          std::any_of(out.begin(), out.end(), [&](const Condition& k) { return Same(k.c, c); });
      if (!seen) out.push_back({axis, axis + "_" + v, c});
    }
  return out;
}

// What a study's size depends on: the values per swept axis, frames, extractors, settings.
struct StudySize {
  std::map<std::string, double> values;  // per swept axis
  double frames{8}, extractors{7}, settings{2};
  double Renders() const {
    double conditions = 1;
    for (const auto& [axis, n] : values) conditions += n;
    return conditions * frames * 2;
  }
  double Extractions() const { return Renders() * extractors * settings; }
};

// Refuses a study whose renders (conditions x frames x cameras) or extractions (renders x
// extractors x robust settings) exceed the limits, before anything renders, naming the key that
// drives the size.
void CheckStudySize(const Spec& s, const WorkLimits& limits) {
  StudySize z;
  for (const auto& [axis, v] : s.sweeps) z.values[axis] = static_cast<double>(v.size());
  z.frames = s.frames;
  z.extractors = static_cast<double>(s.extractors.size());
  z.settings = static_cast<double>(s.robust.size());
  std::vector<SizeDriver<StudySize>> drivers = {
      {"material_study.frames", [](StudySize* x) { x->frames = 8; }}};
  for (const auto& [axis, n] : z.values) {
    const std::string a = axis;
    drivers.push_back({"material_study.sweeps." + a, [a](StudySize* x) { x->values[a] = 1; }});
  }
  drivers.push_back({"material_study.extractors", [](StudySize* x) { x->extractors = 7; }});
  drivers.push_back({"material_study.robust", [](StudySize* x) { x->settings = 2; }});
  using Size = double (StudySize::*)() const;
  const std::pair<WorkKind, Size> kinds[] = {{WorkKind::kRenders, &StudySize::Renders},
                                             {WorkKind::kExtractions, &StudySize::Extractions}};
  for (const auto& k : kinds) {
    const Size size = k.second;  // a plain variable: clang 14 cannot capture a binding
    const double predicted = (z.*size)();
    if (WithinLimit(limits, k.first, predicted)) continue;
    const std::string key = DrivingKey(
        z, drivers, [size](const StudySize& x) { return (x.*size)(); }, limits.Of(k.first));
    CheckWork({limits, s.sources}, k.first, predicted, key);
  }
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// A value for people: six significant digits.
std::string Short(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// `text` as a YAML single-quoted scalar (a path with ': ' or '#' in it stays one value).
std::string SingleQuoted(const std::string& text) {
  std::string out = "'";
  for (char ch : text) out += ch == '\'' ? std::string("''") : std::string(1, ch);
  return out + "'";
}

std::string Vec(const Eigen::Vector3d& v) {
  return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]";
}

// Writes `folder`/scene.yaml and wall.stl: the corner in condition `c`, a single pass along y
// over `frames` frames 1 mm apart, the line along x crossing floor and wall.
fs::path WriteConditionScene(const Spec& s, const Condition& k, const fs::path& folder) {
  fs::create_directories(folder);
  CornerTarget t = s.target;
  t.wall_angle_deg = k.c.wall_angle_deg;
  t.Check(s.sources.Of("material_study.target"));
  WriteBinaryStl(t.Wall(), folder / "wall.stl");
  const BoxSolid floor = t.Floor();
  const double half = 0.5 * (s.frames - 1);
  std::ostringstream y;
  y << "# Written by povscan material-study from " << s.file.string() << ": condition " << k.name
    << ".\n# `povscan scan` on this file repeats its scan.\n"
    << "workpiece:\n  material: { albedo: " << Num(k.c.albedo)
    << ", specular: " << Num(k.c.specular) << ", roughness: " << Num(k.c.roughness)
    << ", metal_colour: " << Num(k.c.metal_colour) << ", reflection: " << Num(k.c.reflection)
    << " }\n  parts:\n    - box: { min: " << Vec(floor.min) << ", max: " << Vec(floor.max)
    << " }\n    - mesh: { file: wall.stl }\nprobe: " << SingleQuoted(s.probe.string()) << "\n"
    << "scan:\n  pattern: raster\n  pass_direction: y\n  region: { min: [-0.5, " << Num(-half)
    << "], max: [0.5, " << Num(std::max(half, 0.5)) << "] }\n  standoff: " << Num(s.standoff_mm)
    << "\n  speed: 50\n  frame_rate: 50\n  acceleration: 0\n  max_frames: " << s.frames << "\n";
  if (s.noise != "none") y << "sensor: { preset: " << s.noise << " }\n";
  WriteText(folder / "scene.yaml", y.str());
  return folder / "scene.yaml";
}

MaterialStudyRow RowOf(const Condition& k,
                       const image_proc::ExtractorChoice& e,
                       bool robust,
                       const ReconstructSummary& r) {
  MaterialStudyRow row;
  row.axis = k.axis;
  row.name = k.name;
  row.condition = k.c;
  row.extractor = image_proc::ExtractorName(e);
  row.robust = robust;
  const auto& st = r.stripe;
  auto ratio = [](size_t a, size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
  row.truth_valid = st.truth_valid;
  row.detected = st.detected;
  row.false_rate = ratio(st.false_detections + st.wrong, st.detected);
  row.ghost_rate = ratio(st.ghost_detections, st.detected);
  row.dropout_rate = ratio(st.missed, st.truth_valid);
  row.points = r.points;
  row.rms_mm = r.errors.rms_mm;
  row.p95_mm = r.errors.p95_mm;
  row.outliers = r.errors.outliers;
  row.precision = r.rejection ? r.rejection->Precision() : std::nan("");
  row.recall = r.rejection ? r.rejection->Recall() : std::nan("");
  if (r.rejection)
    row.saturated = r.rejection->rejected[static_cast<int>(image_proc::RejectReason::kSaturation)];
  return row;
}

// Renders condition `k` once, then reconstructs it with every extractor and robust setting.
std::vector<MaterialStudyRow> RunCondition(const Spec& s,
                                           const Condition& k,
                                           const fs::path& folder,
                                           const MaterialStudyOptions& options) {
  const fs::path scene = WriteConditionScene(s, k, folder);
  ScanOptions o;
  o.processes = options.processes;
  o.progress = false;
  o.html_report = false;
  o.coverage = false;
  o.full_frame = true;  // every row: the wall's stripe and every ghost, wherever they fall
  o.limits = options.limits;
  RenderScan(LoadSceneConfig(scene, options.limits), folder, o);
  std::vector<MaterialStudyRow> rows;
  for (const auto& e : s.extractors)
    for (bool robust : s.robust) {
      o.extractor = e.method;
      o.extractor_plugin = e.plugin;
      o.robust = robust;
      rows.push_back(RowOf(k, e, robust, ReconstructScan(folder, o)));
    }
  return rows;
}

std::string Fixed(double v, int digits) {
  if (std::isnan(v)) return "-";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

void WriteCsv(const std::vector<MaterialStudyRow>& rows, const fs::path& file) {
  std::ostringstream o;
  o << "axis,condition,albedo,specular,roughness,metal_colour,reflection,wall_angle_deg,"
       "extractor,robust,truth_valid,detected,false_rate,ghost_rate,dropout_rate,points,rms_mm,"
       "p95_mm,outliers,precision,recall,saturation_rejections\n";
  for (const auto& r : rows) {
    const auto& c = r.condition;
    o << r.axis << "," << r.name << "," << Num(c.albedo) << "," << Num(c.specular) << ","
      << Num(c.roughness) << "," << Num(c.metal_colour) << "," << Num(c.reflection) << ","
      << Num(c.wall_angle_deg) << "," << r.extractor << "," << (r.robust ? "on" : "off") << ","
      << r.truth_valid << "," << r.detected << "," << Num(r.false_rate) << "," << Num(r.ghost_rate)
      << "," << Num(r.dropout_rate) << "," << r.points << "," << Num(r.rms_mm) << ","
      << Num(r.p95_mm) << "," << r.outliers << ","
      << (std::isnan(r.precision) ? "" : Num(r.precision)) << ","
      << (std::isnan(r.recall) ? "" : Num(r.recall)) << "," << r.saturated << "\n";
  }
  WriteText(file, o.str());
}

std::string Label(const MaterialStudyRow& r) {
  return r.extractor + (r.robust ? " robust" : " plain");
}

double AxisValue(const MaterialCondition& c, const std::string& axis) {
  if (axis == "albedo") return c.albedo;
  if (axis == "specular") return c.specular;
  if (axis == "roughness") return c.roughness;
  if (axis == "metal_colour") return c.metal_colour;
  if (axis == "reflection") return c.reflection;
  return c.wall_angle_deg;
}

// The rows of `axis`'s sweep (its values and the base's), ordered by the axis's value.
std::vector<const MaterialStudyRow*> AxisRows(const std::vector<MaterialStudyRow>& rows,
                                              const std::string& axis) {
  std::vector<const MaterialStudyRow*> out;
  for (const auto& r : rows)
    if (r.axis == axis || r.axis == "base") out.push_back(&r);
  std::stable_sort(out.begin(), out.end(), [&](const auto* a, const auto* b) {
    return AxisValue(a->condition, axis) < AxisValue(b->condition, axis);
  });
  return out;
}

// One table per swept axis: a row per extractor and setting, a column per value, each cell
// "false % / dropout % / RMS mm".
std::string AxisTable(const Spec& s,
                      const std::vector<MaterialStudyRow>& rows,
                      const std::string& axis) {
  const auto in = AxisRows(rows, axis);
  std::vector<double> values;
  for (const auto* r : in)
    if (values.empty() || values.back() != AxisValue(r->condition, axis))
      values.push_back(AxisValue(r->condition, axis));
  std::ostringstream o;
  o << "\n## Against " << axis << "\n\nEach cell: false detections % / dropouts % / RMS mm.\n\n"
    << "| extractor | robust |";
  for (double v : values) o << " " << axis << " " << Short(v) << " |";
  o << "\n| --- | --- |";
  for (size_t i = 0; i < values.size(); ++i) o << " --- |";
  for (const auto& e : s.extractors)
    for (bool robust : s.robust) {
      o << "\n| " << image_proc::ExtractorName(e) << " | " << (robust ? "on" : "off") << " |";
      for (double v : values)
        for (const auto* r : in)
          if (r->extractor == image_proc::ExtractorName(e) && r->robust == robust &&
              AxisValue(r->condition, axis) == v) {
            o << " " << Fixed(100 * r->false_rate, 2) << " / " << Fixed(100 * r->dropout_rate, 2)
              << " / " << Fixed(r->rms_mm, 4) << " |";
            break;
          }
    }
  o << "\n";
  return o.str();
}

void WriteMarkdown(const Spec& s, const std::vector<MaterialStudyRow>& rows, const fs::path& file) {
  std::ostringstream o;
  const auto& b = s.base;
  o << "# Material study: " << s.file.filename().string() << "\n\nBase: albedo " << Short(b.albedo)
    << ", specular " << Short(b.specular) << ", roughness " << Short(b.roughness)
    << ", metal_colour " << Short(b.metal_colour) << ", reflection " << Short(b.reflection)
    << ", wall " << Short(b.wall_angle_deg) << " deg; sensor " << s.noise << "; " << s.frames
    << " frames per condition, both cameras.\n\n"
    << "| extractor | robust | false % | ghost % | dropout % | points | RMS mm | p95 mm | "
       "outliers | precision | recall | rejected: saturation |\n| --- | --- | --- | --- | --- | "
       "--- | --- | "
       "--- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    if (r.axis != "base") continue;
    o << "| " << r.extractor << " | " << (r.robust ? "on" : "off") << " | "
      << Fixed(100 * r.false_rate, 2) << " | " << Fixed(100 * r.ghost_rate, 2) << " | "
      << Fixed(100 * r.dropout_rate, 2) << " | " << r.points << " | " << Fixed(r.rms_mm, 4) << " | "
      << Fixed(r.p95_mm, 4) << " | " << r.outliers << " | " << Fixed(r.precision, 3) << " | "
      << Fixed(r.recall, 3) << " | " << r.saturated << " |\n";
  }
  for (const auto& [axis, values] : s.sweeps) o << AxisTable(s, rows, axis);
  WriteText(file, o.str());
}

// study_METRIC_vs_AXIS.png: a curve per extractor (its colour) and setting (robust solid, plain
// dashed).
void WritePlots(const Spec& s, const std::vector<MaterialStudyRow>& rows, const fs::path& dir) {
  const std::vector<std::pair<std::string, std::string>> metrics = {
      {"false_rate", "false detections (fraction)"},
      {"dropout_rate", "dropouts (fraction)"},
      {"rms_mm", "3D RMS (mm, log)"}};
  for (const auto& [axis, values] : s.sweeps)
    for (const auto& [metric, label] : metrics) {
      std::vector<plot::PlotSeries> series;
      for (size_t e = 0; e < s.extractors.size(); ++e)
        for (bool robust : s.robust) {
          plot::PlotSeries ps;
          ps.colour = static_cast<int>(e);
          ps.dashed = !robust;
          for (const auto* r : AxisRows(rows, axis)) {
            if (r->extractor != image_proc::ExtractorName(s.extractors[e]) || r->robust != robust)
              continue;
            ps.label = Label(*r);
            ps.x.push_back(AxisValue(r->condition, axis));
            ps.y.push_back(metric == "false_rate"     ? r->false_rate
                           : metric == "dropout_rate" ? r->dropout_rate
                                                      : r->rms_mm);
          }
          series.push_back(ps);
        }
      plot::PlotSpec spec;
      spec.title = label + " against " + axis + " (dashed: plain)";
      spec.x_label = axis;
      spec.y_label = label;
      spec.log_y = metric == "rms_mm";
      spec.height = std::max(560, 90 + 22 * static_cast<int>(series.size()));
      plot::WriteLinePlot(series, spec, dir / ("study_" + metric + "_vs_" + axis + ".png"));
    }
}

}  // namespace

std::vector<MaterialStudyRow> RunMaterialStudy(const fs::path& config,
                                               const fs::path& dir,
                                               const MaterialStudyOptions& options) {
  Spec s = LoadSpec(config);
  for (const auto& e : options.extra_extractors) s.extractors.push_back(e);
  std::set<std::string> names;
  for (const auto& e : s.extractors)
    POVSCAN_THROW_UNLESS(names.insert(image_proc::ExtractorName(e)).second,
                         s.sources.Of("material_study.extractors"),
                         "extractor '",
                         image_proc::ExtractorName(e),
                         "' is listed twice (in the file or with --extractor)");
  CheckStudySize(s, options.limits);
  const auto conditions = Conditions(s);
  fs::create_directories(dir);
  std::vector<MaterialStudyRow> rows;
  for (size_t i = 0; i < conditions.size(); ++i) {
    const auto& k = conditions[i];
    if (options.progress)
      std::cerr << "material-study: condition " << i + 1 << "/" << conditions.size() << " ("
                << k.name << ")\n";
    const auto more = RunCondition(s, k, dir / "conditions" / k.name, options);
    rows.insert(rows.end(), more.begin(), more.end());
  }
  WriteCsv(rows, dir / "material_study.csv");
  WriteMarkdown(s, rows, dir / "material_study.md");
  WritePlots(s, rows, dir);
  return rows;
}

}  // namespace povscan::pipeline
