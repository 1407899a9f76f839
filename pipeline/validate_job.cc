#include "pipeline/validate_job.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include "cloud/ground_truth.h"
#include "cloud/stripe_score.h"
#include "core/error.h"
#include "core/ray_caster.h"
#include "core/work_limits.h"
#include "image_proc/image_file.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/files.h"
#include "plot/line_plot.h"
#include "report/html_report.h"
#include "scene_gen/frame_job.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

const std::vector<std::string> kNoiseLevels = {"none", "low", "industrial_cmos", "high"};

std::vector<image_proc::ExtractorChoice> BuiltIns() {
  std::vector<image_proc::ExtractorChoice> all;
  for (auto m : image_proc::AllMethods()) all.push_back({m, ""});
  return all;
}

struct Target {
  std::string kind{"plane"};  // plane | sphere
  double depth_mm{150};       // from O to the target (its top for a sphere)
  double radius_mm{60};       // sphere only
};

struct Spec {
  fs::path file;
  Probe probe;
  Target target;
  ValidateCondition base;
  std::map<std::string, std::vector<std::string>> sweeps;  // axis -> values (as text)
  std::vector<std::string> grid;                           // two axes swept as a cross product
  std::vector<image_proc::ExtractorChoice> extractors = BuiltIns();
  int first_column{40}, last_column{439};
  int repeats{2};
  KeySources sources;  // for size refusals
};

const std::vector<std::string> kAxes = {
    "noise", "stripe_sigma_mm", "slope_deg", "albedo", "skew_deg", "average_px"};

void SetAxis(ValidateCondition* c, const std::string& axis, const YamlNode& v) {
  if (axis == "noise") {
    const std::string s = v.AsString();
    POVSCAN_THROW_UNLESS(std::count(kNoiseLevels.begin(), kNoiseLevels.end(), s),
                         v.Source(),
                         "noise '",
                         s,
                         "' is not one of none | low | industrial_cmos | high");
    c->noise = s;
  } else if (axis == "stripe_sigma_mm") {
    c->stripe_sigma_mm = v.AsDouble();
    CheckRange(v, c->stripe_sigma_mm, Positive());
  } else if (axis == "slope_deg") {
    c->slope_deg = v.AsDouble();
    CheckRange(v, c->slope_deg, Between(-60, 60));
  } else if (axis == "albedo") {
    c->albedo = v.AsDouble();
    CheckRange(v, c->albedo, {0, 1, false, true});
  } else if (axis == "skew_deg") {
    c->skew_deg = v.AsDouble();
    CheckRange(v, c->skew_deg, Between(-45, 45));
  } else if (axis == "average_px") {
    c->average_px = v.AsInt32();
    CheckRange(v, c->average_px, Between(1, 400));
  } else {
    throw Error(v.Source(), Str("unknown sweep axis '", axis, "'"));
  }
}

Spec LoadSpec(const fs::path& file) {
  Spec s;
  s.file = fs::absolute(file);
  const YamlNode root = LoadYamlFile(s.file);
  YamlMap top(root);
  const YamlNode v = top.Need("validate");
  top.Finish();
  YamlMap m(v);
  const YamlNode probe = m.Need("probe");
  s.probe = probe.IsScalar() ? LoadProbe(LoadYamlFile(probe.AsPath())) : LoadProbe(probe);
  if (auto t = m.Maybe("target")) {
    YamlMap tm(*t);
    tm.GetChoice("kind", &s.target.kind, {"plane", "sphere"});
    tm.Get("depth_mm", &s.target.depth_mm, Between(s.probe.near_mm, s.probe.far_mm));
    tm.Get("radius_mm", &s.target.radius_mm, Positive());
    tm.Finish();
  }
  if (auto b = m.Maybe("base")) {
    YamlMap bm(*b);
    for (const auto& axis : kAxes)
      if (auto n = bm.Maybe(axis)) SetAxis(&s.base, axis, *n);
    bm.Finish();
  }
  if (auto sw = m.Maybe("sweeps")) {
    YamlMap sm(*sw);
    for (const auto& axis : kAxes)
      if (auto n = sm.Maybe(axis)) {
        for (const YamlNode& e : n->Elements()) {
          ValidateCondition probe_c;
          SetAxis(&probe_c, axis, e);  // validates the value
          s.sweeps[axis].push_back(e.AsString());
        }
      }
    sm.Finish();
  }
  if (auto g = m.Maybe("grid")) {
    for (const YamlNode& e : g->Elements()) {
      const std::string axis = e.AsString();
      POVSCAN_THROW_UNLESS(s.sweeps.count(axis), e.Source(), "grid axis '", axis, "' has no sweep");
      s.grid.push_back(axis);
    }
    POVSCAN_THROW_UNLESS(s.grid.size() == 2, g->Source(), "grid takes exactly two axes");
  }
  if (auto e = m.Maybe("extractors")) {
    s.extractors.clear();
    for (const YamlNode& n : e->Elements())
      s.extractors.push_back(
          image_proc::ParseExtractor(n.AsString(), n.Source(), s.file.parent_path()));
  }
  if (auto c = m.Maybe("columns")) {
    const auto v2 = c->AsVector2();
    s.first_column = static_cast<int>(v2.x());
    s.last_column = static_cast<int>(v2.y());
    POVSCAN_THROW_UNLESS(s.first_column >= 0 && s.last_column < s.probe.cameras[0].width &&
                             s.first_column < s.last_column,
                         c->Source(),
                         "columns must lie in [0, ",
                         s.probe.cameras[0].width - 1,
                         "]");
  }
  m.Get("repeats", &s.repeats, Between(1, 100));
  m.Finish();
  s.sources = KeySources(root);
  return s;
}

// What a sweep's size depends on: the values per swept axis, the grid, extractors, repeats.
struct SweepSize {
  std::map<std::string, double> values;  // per swept axis
  std::string grid_a, grid_b;            // empty: no grid
  double extractors{0}, repeats{1};
  double Extractions() const {
    double conditions = 1;
    for (const auto& [axis, n] : values) conditions += n;
    if (!grid_a.empty()) conditions += values.at(grid_a) * values.at(grid_b);
    return conditions * extractors * repeats;
  }
};

// Refuses a sweep whose stripe extractions (conditions x extractors x repeats) exceed the limit
// before its conditions are listed, naming the grid, a sweep, the extractors or the repeats.
void CheckSweepSize(const Spec& s, const WorkLimits& limits) {
  SweepSize z;
  for (const auto& [axis, v] : s.sweeps) z.values[axis] = static_cast<double>(v.size());
  if (s.grid.size() == 2) z.grid_a = s.grid[0], z.grid_b = s.grid[1];
  z.extractors = static_cast<double>(s.extractors.size());
  z.repeats = s.repeats;
  if (WithinLimit(limits, WorkKind::kExtractions, z.Extractions())) return;
  std::vector<SizeDriver<SweepSize>> drivers = {
      {"validate.grid", [](SweepSize* x) { x->grid_a.clear(); }}};
  for (const auto& [axis, n] : z.values) {
    const std::string a = axis;
    drivers.push_back({"validate.sweeps." + a, [a](SweepSize* x) { x->values[a] = 1; }});
  }
  drivers.push_back({"validate.extractors", [](SweepSize* x) { x->extractors = 7; }});
  drivers.push_back({"validate.repeats", [](SweepSize* x) { x->repeats = 2; }});
  const std::string key = DrivingKey(
      z,
      drivers,
      [](const SweepSize& x) { return x.Extractions(); },
      limits.Of(WorkKind::kExtractions));
  CheckWork({limits, s.sources}, WorkKind::kExtractions, z.Extractions(), key);
}

// Two extractors of one name (a method twice, two plug-ins of one file name) would share their
// rows in validation.csv and their plots: refused.
void CheckDistinctNames(const Spec& s) {
  std::set<std::string> names;
  for (const auto& m : s.extractors)
    POVSCAN_THROW_UNLESS(names.insert(image_proc::ExtractorName(m)).second,
                         s.file.string() + " key 'validate.extractors'",
                         "extractor '",
                         image_proc::ExtractorName(m),
                         "' is listed twice (with --extractor)");
}

ValidateCondition With(ValidateCondition c, const std::string& axis, const std::string& value) {
  SetAxis(&c, axis, LoadYamlString(value));
  return c;
}

std::string GeometryKey(const ValidateCondition& c) {
  return Str(c.stripe_sigma_mm, "_", c.slope_deg, "_", c.albedo, "_", c.skew_deg);
}

Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(DegToRad(deg), Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(DegToRad(deg), Vector3d::UnitY()).toRotationMatrix();
}

// The plane's normal (towards the probe) for a slope about x_P and a tilt about y_P.
Vector3d PlaneNormal(double slope_deg, double tilt_deg) {
  return Ry(tilt_deg) * Rx(slope_deg) * Vector3d(0, 0, -1);
}

// The image angle of the stripe on that plane, at the centre of camera 0.
double ImageSkew(const Probe& p, double depth, double slope, double tilt) {
  const Vector3d n = PlaneNormal(slope, tilt);
  auto on_line = [&](double x) { return Vector3d(x, 0, depth - n.x() * x / n.z()); };
  const auto a = p.cameras[0].Project(on_line(-5)), b = p.cameras[0].Project(on_line(5));
  return RadToDeg(std::atan2(b.y() - a.y(), b.x() - a.x()));
}

Workpiece MakeTarget(const Spec& s, const ValidateCondition& c, double tilt) {
  Workpiece w;
  w.albedo = c.albedo;
  if (s.target.kind == "sphere") {
    w.parts.push_back(
        SphereSolid{Vector3d(0, 0, s.target.depth_mm + s.target.radius_mm), s.target.radius_mm});
    return w;
  }
  const Vector3d n = PlaneNormal(c.slope_deg, tilt), o(0, 0, s.target.depth_mm);
  const Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  // A closed slab 300 x 300 x 20 mm whose front face is the target plane (closed, so that the
  // ground truth can tell its surface from its inside).
  Eigen::Matrix3d edges;  // (b, a, -n) is right-handed since a x b = n
  edges << 300 * b, 300 * a, -20 * n;
  MeshSolid m = MakeBoxMesh(o - 0.5 * (edges.col(0) + edges.col(1)), edges);
  m.source = "validation plane";
  w.parts.push_back(m);
  return w;
}

struct Geometry {
  ValidateCondition cond;
  Workpiece workpiece;
  Probe probe;
  std::vector<std::vector<cloud::TruthCrossing>> truth;
  int first_row{0}, last_row{0};
  fs::path image;
};

bool SameCondition(const ValidateCondition& a, const ValidateCondition& b) {
  return a.noise == b.noise && a.stripe_sigma_mm == b.stripe_sigma_mm &&
         a.slope_deg == b.slope_deg && a.albedo == b.albedo && a.skew_deg == b.skew_deg &&
         a.average_px == b.average_px;
}

// The base, each axis varied alone, and the grid's cross product; each condition once.
std::vector<ValidateCondition> Conditions(const Spec& s) {
  std::vector<ValidateCondition> conds = {s.base};
  auto add = [&](const ValidateCondition& c) {
    for (const auto& d : conds)
      if (SameCondition(c, d)) return;
    conds.push_back(c);
  };
  for (const auto& [axis, values] : s.sweeps)
    for (const auto& v : values) add(With(s.base, axis, v));
  if (s.grid.size() == 2)
    for (const auto& v1 : s.sweeps.at(s.grid[0]))
      for (const auto& v2 : s.sweeps.at(s.grid[1]))
        add(With(With(s.base, s.grid[0], v1), s.grid[1], v2));
  return conds;
}

// The tilt about y_P that turns the stripe by `skew_deg` in the image (bisection).
double TiltForSkew(const Spec& s, const ValidateCondition& c) {
  if (s.target.kind != "plane" || c.skew_deg == 0) return 0;
  double lo = -70, hi = 70;
  const bool rising = ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, hi) >
                      ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, lo);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    ((ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, mid) < c.skew_deg) == rising ? lo : hi) =
        mid;
  }
  return 0.5 * (lo + hi);
}

// The target of condition `c`, its truth and the rows its stripe can reach, and its render job.
Geometry PrepareGeometry(const Spec& s,
                         const ValidateCondition& c,
                         const fs::path& dir,
                         std::vector<scene_gen::RenderJob>* jobs) {
  const RigidTransform X_WP = RigidTransform::Identity();  // the world is the probe frame here
  const std::string key = GeometryKey(c);
  Geometry g;
  g.cond = c;
  g.probe = s.probe;
  g.probe.laser.stripe_sigma_mm = c.stripe_sigma_mm;
  g.workpiece = MakeTarget(s, c, TiltForSkew(s, c));
  const RayCaster truth(g.workpiece);
  g.truth = cloud::TrueStripe(g.probe, 0, X_WP, truth, 0, -1);
  double vmin = 1e9, vmax = -1e9;
  for (int u = s.first_column; u <= s.last_column; ++u)
    for (const auto& t : g.truth[u])
      if (t.flag == cloud::TruthFlag::kValid)
        vmin = std::min(vmin, t.v), vmax = std::max(vmax, t.v);
  POVSCAN_THROW_UNLESS(
      vmin <= vmax, s.file.string(), "the target shows no stripe for condition ", key);
  const int H = g.probe.cameras[0].height;
  g.first_row = std::max(0, static_cast<int>(vmin) - 20);
  g.last_row = std::min(H - 1, static_cast<int>(vmax) + 20);
  const fs::path sub = dir / "renders" / scene_gen::HashText(key).substr(0, 12);
  std::string dep_key = scene_gen::WriteWorkpieceInclude(g.workpiece, sub / "workpiece.inc");
  const std::string lens_key = scene_gen::WriteLensIncludes(  // a distorted probe's mesh camera
      g.probe,
      std::vector<std::array<int, 2>>(g.probe.cameras.size(), {g.first_row, g.last_row}),
      1,
      "none",
      sub);
  if (!lens_key.empty()) dep_key = scene_gen::HashText(dep_key + lens_key);
  jobs->push_back(scene_gen::FrameJob(g.probe,
                                      0,
                                      X_WP,
                                      g.workpiece,
                                      sub / "frame.pov",
                                      sub / "frame.png",
                                      {g.first_row, g.last_row},
                                      dep_key));
  g.image = jobs->back().image_file;
  return g;
}

// One extractor under one condition: every repeat's profile scored against the truth.
ValidateRow ScoreCondition(const Spec& s,
                           const Geometry& g,
                           const ValidateCondition& c,
                           const image_proc::ExtractorChoice& m,
                           const cv::Mat& ideal) {
  cloud::StripeScoreParams sp;
  sp.first_column = s.first_column;
  sp.last_column = s.last_column;
  sp.average_px = c.average_px;
  cloud::StripeScore score;
  for (int rep = 0; rep < (c.noise == "none" ? 1 : s.repeats); ++rep) {
    cv::Mat img = ideal;
    image_proc::ExtractorParams ep;
    ep.method = m.method;
    ep.plugin = m.plugin;
    if (c.noise != "none") {
      image_proc::SensorParams sensor = image_proc::SensorPreset(c.noise);
      sensor.seed = 1000 + rep;
      img = image_proc::NormalizeDigital(
          image_proc::ApplySensor(ideal, sensor, std::hash<std::string>{}(GeometryKey(c))),
          sensor.bit_depth);
      ep.background = -1;
    }
    const auto prof = image_proc::ExtractStripe(
        img,
        ep,
        g.first_row,
        g.last_row,
        Str(g.image.string(), " (noise ", c.noise, ", repeat ", rep, ")"));
    score.Add(cloud::ScoreStripe(prof, g.truth, g.probe, 0, sp));
  }
  ValidateRow r;
  static_cast<cloud::StripeFigures&>(r) = cloud::FiguresOf(score);
  r.extractor = image_proc::ExtractorName(m);
  r.condition = c;
  return r;
}

bool IsBaseExcept(const Spec& s, const ValidateCondition& c, const std::string& axis) {
  const ValidateCondition& b = s.base;
  return (axis == "noise" || c.noise == b.noise) &&
         (axis == "stripe_sigma_mm" || c.stripe_sigma_mm == b.stripe_sigma_mm) &&
         (axis == "slope_deg" || c.slope_deg == b.slope_deg) &&
         (axis == "albedo" || c.albedo == b.albedo) &&
         (axis == "skew_deg" || c.skew_deg == b.skew_deg) &&
         (axis == "average_px" || c.average_px == b.average_px);
}

std::string AxisValue(const ValidateCondition& c, const std::string& axis) {
  return axis == "noise"             ? c.noise
         : axis == "stripe_sigma_mm" ? Str(c.stripe_sigma_mm)
         : axis == "slope_deg"       ? Str(c.slope_deg)
         : axis == "albedo"          ? Str(c.albedo)
         : axis == "skew_deg"        ? Str(c.skew_deg)
                                     : Str(c.average_px);
}

std::string CsvTable(const std::vector<ValidateRow>& rows) {
  std::ostringstream csv;
  csv << "extractor,noise,stripe_sigma_mm,slope_deg,albedo,skew_deg,average_px,samples,bias_px,"
         "rms_px,p99_px,false_rate,dropout_rate,rms_mm\n";
  for (const auto& r : rows) {
    const auto& c = r.condition;
    csv << std::setprecision(6) << r.extractor << ',' << c.noise << ',' << c.stripe_sigma_mm << ','
        << c.slope_deg << ',' << c.albedo << ',' << c.skew_deg << ',' << c.average_px << ','
        << r.samples << ',' << r.bias_px << ',' << r.rms_px << ',' << r.p99_px << ','
        << r.false_rate << ',' << r.dropout_rate << ',' << r.rms_mm << '\n';
  }
  return csv.str();
}

// The targets: the best noise-free row and the best row with the default sensor preset.
std::string TargetsMarkdown(const Spec& s, const std::vector<ValidateRow>& rows) {
  const ValidateRow* best_clean = nullptr;
  const ValidateRow* best_default = nullptr;
  for (const auto& r : rows) {
    if (r.samples == 0 || !IsBaseExcept(s, r.condition, "noise")) continue;
    if (r.condition.noise == "none" && (!best_clean || r.rms_px < best_clean->rms_px))
      best_clean = &r;
    if (r.condition.noise == "industrial_cmos" &&
        (!best_default || r.rms_mm < best_default->rms_mm))
      best_default = &r;
  }
  std::ostringstream md;
  md << std::fixed << std::setprecision(4) << "\n## Targets\n\n";
  if (!best_clean && !best_default)
    md << "- None measured: the issue's targets are for the base condition without noise and "
          "with the industrial_cmos preset; this sweep has neither.\n";
  if (best_clean)
    md << "- Noise-free, base condition: best extractor `" << best_clean->extractor << "`, RMS "
       << best_clean->rms_px << " px (target <= 0.02), bias " << best_clean->bias_px
       << " px (target within +/-0.01).\n";
  if (best_default)
    md << "- Default sensor preset (industrial_cmos), base condition: best 3D RMS `"
       << best_default->extractor << "` " << best_default->rms_mm << " mm (target <= 0.031 mm).\n";
  return md.str();
}

std::string MarkdownReport(const Spec& s, const std::vector<ValidateRow>& rows, size_t renders) {
  std::ostringstream md;
  md << "# Stripe-extractor validation\n\nConfig `" << s.file.string() << "`: " << s.target.kind
     << " target at " << s.target.depth_mm << " mm, columns " << s.first_column << "-"
     << s.last_column << ", " << renders << " renders. Base condition: noise " << s.base.noise
     << ", stripe sigma " << s.base.stripe_sigma_mm << " mm, slope " << s.base.slope_deg
     << " deg, albedo " << s.base.albedo << ", skew " << s.base.skew_deg << " deg, averaging "
     << s.base.average_px << " px.\n";
  md << TargetsMarkdown(s, rows);
  // A section per swept axis (the base condition and each value of that axis); the base alone
  // if nothing is swept.
  std::vector<std::string> sections;
  for (const auto& axis : kAxes)
    if (s.sweeps.count(axis)) sections.push_back(axis);
  if (sections.empty()) sections.push_back(kAxes.front());
  md << std::fixed << std::setprecision(4);
  for (const auto& axis : sections) {
    md << "\n## " << axis << "\n\n| extractor | " << axis
       << " | samples | bias px | rms px | p99 px | false | dropout | rms mm |\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : rows) {
      if (!IsBaseExcept(s, r.condition, axis)) continue;
      md << "| " << r.extractor << " | " << AxisValue(r.condition, axis) << " | " << r.samples
         << " | " << r.bias_px << " | " << r.rms_px << " | " << r.p99_px << " | " << r.false_rate
         << " | " << r.dropout_rate << " | " << r.rms_mm << " |\n";
    }
  }
  return md.str();
}

// Error against noise (or skew), one curve per extractor.
void PlotAxis(const Spec& s,
              const std::vector<ValidateRow>& rows,
              const std::string& axis,
              const fs::path& file,
              const std::string& xlabel) {
  std::vector<plot::PlotSeries> series;
  for (const auto& m : s.extractors) {
    std::vector<std::pair<double, double>> pts;
    for (const auto& r : rows) {
      if (r.extractor != image_proc::ExtractorName(m) || !IsBaseExcept(s, r.condition, axis) ||
          r.samples == 0)
        continue;
      const auto& c = r.condition;
      const double x =
          axis == "noise"
              ? std::find(kNoiseLevels.begin(), kNoiseLevels.end(), c.noise) - kNoiseLevels.begin()
              : c.skew_deg;
      pts.push_back({x, r.rms_px});
    }
    std::stable_sort(
        pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    plot::PlotSeries ps{image_proc::ExtractorName(m), {}, {}};
    for (const auto& [x, y] : pts) ps.x.push_back(x), ps.y.push_back(y);
    series.push_back(ps);
  }
  plot::PlotSpec spec;
  spec.title = "Stripe error against " + axis;
  spec.x_label = xlabel;
  spec.y_label = "RMS stripe error (px, log)";
  spec.log_y = true;
  plot::WriteLinePlot(series, spec, file);
}

// An extractor's grid plot: grid_NAME.png (a plug-in's "plugin:STEM" as plugin_STEM).
std::string GridPlotName(const image_proc::ExtractorChoice& m) {
  std::string name = image_proc::ExtractorName(m);
  std::replace(name.begin(), name.end(), ':', '_');
  return "grid_" + name + ".png";
}

// O'Gorman's grid: per extractor, the error against the second grid axis, a curve per value of
// the first.
void PlotGrid(const Spec& s, const std::vector<ValidateRow>& rows, const fs::path& dir) {
  for (const auto& m : s.extractors) {
    std::vector<plot::PlotSeries> series;
    for (const auto& v1 : s.sweeps.at(s.grid[0])) {
      plot::PlotSeries ps;
      ps.label = s.grid[0] + " " + v1;
      const ValidateCondition c1 = With(s.base, s.grid[0], v1);
      for (const auto& v2 : s.sweeps.at(s.grid[1])) {
        const ValidateCondition c = With(c1, s.grid[1], v2);
        for (const auto& r : rows)
          if (r.extractor == image_proc::ExtractorName(m) && SameCondition(r.condition, c) &&
              r.samples > 0) {
            ps.x.push_back(LoadYamlString(v2).AsDouble());
            ps.y.push_back(r.rms_px);
          }
      }
      series.push_back(ps);
    }
    plot::PlotSpec spec;
    spec.title = image_proc::ExtractorName(m) + ": RMS error against " + s.grid[1];
    spec.x_label = s.grid[1];
    spec.y_label = "RMS stripe error (px, log)";
    spec.log_y = true;
    plot::WriteLinePlot(series, spec, dir / GridPlotName(m));
  }
}

// DIR/report.html: the table, the plots, and the first few targets' renders with the Gaussian
// extractor's stripe and the truth.
void WriteValidationHtml(const Spec& s,
                         const std::map<std::string, Geometry>& geoms,
                         const fs::path& dir) {
  report::ReportInput in;
  in.dir = dir;
  in.title = "povscan validate: " + s.file.stem().string();
  in.summary = Str("Validation file ",
                   s.file.string(),
                   ": ",
                   s.extractors.size(),
                   " extractors against the exact truth, ",
                   geoms.size(),
                   " renders.");
  in.tables = {"validation.csv"};
  in.plots = {"error_vs_noise.png", "error_vs_skew.png"};
  for (const auto& m : s.extractors) in.plots.push_back(GridPlotName(m));
  for (const auto& [key, g] : geoms) {
    if (in.samples.size() >= 3) break;
    const cv::Mat ideal = image_proc::ToFloatImage(image_proc::ReadImageFile(g.image));
    if (ideal.empty()) continue;
    image_proc::ExtractorParams ep;
    ep.method = image_proc::ExtractorMethod::kGaussian3;
    const auto profile = image_proc::ExtractStripe(ideal, ep, g.first_row, g.last_row);
    report::SampleImage sample;
    sample.label = "target " + key + " (gaussian extractor)";
    sample.image = g.image;
    sample.profile = web::ProfileOf(profile, g.truth);
    sample.profile.first_row = g.first_row;
    sample.profile.last_row = g.last_row;
    in.samples.push_back(std::move(sample));
  }
  report::WriteHtmlReport(in);
}

// Renders shard `shard` of `jobs` (job i when i mod N = K).
void RenderShard(const std::vector<scene_gen::RenderJob>& jobs,
                 const scene_gen::ShardSpec& shard,
                 bool progress) {
  const int n = static_cast<int>(jobs.size());
  POVSCAN_THROW_UNLESS(shard.FramesOf(n) > 0,
                       "--shard",
                       "shard ",
                       shard.Name(),
                       " has no render: the sweep has only ",
                       n,
                       ", so use at most ",
                       n,
                       " shards");
  std::vector<scene_gen::RenderJob> mine;
  for (size_t i = 0; i < jobs.size(); ++i)
    if (shard.Owns(static_cast<int>(i))) mine.push_back(jobs[i]);
  const auto stats = scene_gen::RenderAll(mine, scene_gen::RenderParams{});
  if (progress)
    std::cerr << "validate: shard " << shard.Name() << ": " << mine.size() << " of " << jobs.size()
              << " renders (" << stats.rendered << " new)\n";
}

}  // namespace

int ValidationRenders(const fs::path& config) {
  std::set<std::string> geometries;
  for (const auto& c : Conditions(LoadSpec(config))) geometries.insert(GeometryKey(c));
  return static_cast<int>(geometries.size());
}

std::vector<ValidateRow> RunValidation(const fs::path& config,
                                       const fs::path& dir,
                                       const ValidateOptions& options) {
  Spec s = LoadSpec(config);
  if (options.extractors) s.extractors = *options.extractors;
  s.extractors.insert(
      s.extractors.end(), options.extra_extractors.begin(), options.extra_extractors.end());
  CheckDistinctNames(s);
  CheckSweepSize(s, options.limits);
  fs::create_directories(dir / "renders");
  const std::vector<ValidateCondition> conds = Conditions(s);
  // One render per geometry.
  std::map<std::string, Geometry> geoms;
  std::vector<scene_gen::RenderJob> jobs;
  for (const auto& c : conds)
    if (!geoms.count(GeometryKey(c)))
      geoms.emplace(GeometryKey(c), PrepareGeometry(s, c, dir, &jobs));
  if (options.renders)
    for (const auto& job : jobs)
      options.renders->push_back(fs::relative(job.image_file, dir).generic_string());
  if (options.shard) {
    RenderShard(jobs, *options.shard, options.progress);
    return {};
  }
  const auto stats = scene_gen::RenderAll(jobs, scene_gen::RenderParams{});
  if (options.progress)
    std::cerr << "validate: " << jobs.size() << " renders (" << stats.rendered << " new), "
              << conds.size() << " conditions, " << s.extractors.size() << " extractors\n";
  std::vector<ValidateRow> rows;
  for (const auto& c : conds) {
    const Geometry& g = geoms.at(GeometryKey(c));
    const cv::Mat ideal = image_proc::ToFloatImage(image_proc::ReadImageFile(g.image));
    POVSCAN_THROW_UNLESS(!ideal.empty(), g.image.string(), "render missing or unreadable");
    for (const auto& m : s.extractors) rows.push_back(ScoreCondition(s, g, c, m, ideal));
  }
  WriteText(dir / "validation.csv", CsvTable(rows));
  WriteText(dir / "validation.md", MarkdownReport(s, rows, jobs.size()));
  if (s.sweeps.count("noise"))
    PlotAxis(s,
             rows,
             "noise",
             dir / "error_vs_noise.png",
             "noise: 0 none, 1 low, 2 industrial_cmos, 3 high");
  if (s.sweeps.count("skew_deg"))
    PlotAxis(s, rows, "skew_deg", dir / "error_vs_skew.png", "skew of the stripe (deg)");
  if (s.grid.size() == 2) PlotGrid(s, rows, dir);
  WriteValidationHtml(s, geoms, dir);
  return rows;
}

}  // namespace povscan::pipeline
