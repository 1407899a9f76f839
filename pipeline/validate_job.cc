#include "pipeline/validate_job.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "cloud/ground_truth.h"
#include "cloud/triangulation.h"
#include "core/error.h"
#include "core/ray_caster.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/plot.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

const std::vector<std::string> kNoiseLevels = {"none", "low", "industrial_cmos", "high"};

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
  std::vector<image_proc::ExtractorMethod> extractors = image_proc::AllMethods();
  int first_column{40}, last_column{439};
  int repeats{2};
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
    c->average_px = static_cast<int>(v.AsInt());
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
      s.extractors.push_back(image_proc::ParseMethod(n.AsString(), n.Source()));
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
  return s;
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

}  // namespace

std::vector<ValidateRow> RunValidation(const fs::path& config, const fs::path& dir, bool progress) {
  const Spec s = LoadSpec(config);
  fs::create_directories(dir / "renders");
  // Conditions: the base, each axis varied alone, and the grid's cross product.
  std::vector<ValidateCondition> conds = {s.base};
  auto add = [&](const ValidateCondition& c) {
    for (const auto& d : conds)
      if (d.noise == c.noise && d.stripe_sigma_mm == c.stripe_sigma_mm &&
          d.slope_deg == c.slope_deg && d.albedo == c.albedo && d.skew_deg == c.skew_deg &&
          d.average_px == c.average_px)
        return;
    conds.push_back(c);
  };
  for (const auto& [axis, values] : s.sweeps)
    for (const auto& v : values) add(With(s.base, axis, v));
  if (s.grid.size() == 2)
    for (const auto& v1 : s.sweeps.at(s.grid[0]))
      for (const auto& v2 : s.sweeps.at(s.grid[1]))
        add(With(With(s.base, s.grid[0], v1), s.grid[1], v2));

  // One render per geometry.
  std::map<std::string, Geometry> geoms;
  std::vector<scene_gen::RenderJob> jobs;
  const RigidTransform X_WP = RigidTransform::Identity();  // the world is the probe frame here
  const std::string templates_key = scene_gen::TemplatesKey();
  for (const auto& c : conds) {
    const std::string key = GeometryKey(c);
    if (geoms.count(key)) continue;
    Geometry g;
    g.cond = c;
    g.probe = s.probe;
    g.probe.laser.stripe_sigma_mm = c.stripe_sigma_mm;
    double tilt = 0;
    if (s.target.kind == "plane" && c.skew_deg != 0) {
      double lo = -70, hi = 70;
      const bool rising = ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, hi) >
                          ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, lo);
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        ((ImageSkew(s.probe, s.target.depth_mm, c.slope_deg, mid) < c.skew_deg) == rising ? lo
                                                                                          : hi) =
            mid;
      }
      tilt = 0.5 * (lo + hi);
    }
    g.workpiece = MakeTarget(s, c, tilt);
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
    fs::create_directories(sub);
    const std::string inc = scene_gen::WorkpieceInclude(g.workpiece);
    std::ofstream(sub / "workpiece.inc") << inc;
    scene_gen::RenderJob j;
    j.scene_file = sub / "frame.pov";
    j.scene_text = scene_gen::FrameScene(g.probe, 0, X_WP, c.albedo, "workpiece.inc");
    j.image_file = sub / "frame.png";
    j.width = g.probe.cameras[0].width;
    j.height = H;
    j.first_row = g.first_row;
    j.last_row = g.last_row;
    const std::string lens_key = scene_gen::WriteLensIncludes(  // a distorted probe's mesh camera
        g.probe,
        {{g.first_row, g.last_row}, {g.first_row, g.last_row}},
        1,
        "none",
        sub);
    j.mesh_camera = g.probe.cameras[0].distortion.Any();
    j.dependency_key = scene_gen::HashText(inc + templates_key + lens_key);
    g.image = j.image_file;
    jobs.push_back(j);
    geoms.emplace(key, std::move(g));
  }
  const auto stats = scene_gen::RenderAll(jobs, scene_gen::RenderParams{});
  if (progress)
    std::cerr << "validate: " << jobs.size() << " renders (" << stats.rendered << " new), "
              << conds.size() << " conditions, " << s.extractors.size() << " extractors\n";

  std::vector<ValidateRow> rows;
  for (const auto& c : conds) {
    const Geometry& g = geoms.at(GeometryKey(c));
    const cv::Mat ideal =
        image_proc::ToFloatImage(cv::imread(g.image.string(), cv::IMREAD_UNCHANGED));
    for (auto m : s.extractors) {
      ValidateRow r;
      r.extractor = image_proc::MethodName(m);
      r.condition = c;
      std::vector<double> err, err_mm;
      size_t detected = 0, bad = 0, truth_valid = 0, missed = 0;
      for (int rep = 0; rep < (c.noise == "none" ? 1 : s.repeats); ++rep) {
        cv::Mat img = ideal;
        image_proc::ExtractorParams ep;
        ep.method = m;
        if (c.noise != "none") {
          image_proc::SensorParams sp = image_proc::SensorPreset(c.noise);
          sp.seed = 1000 + rep;
          img = image_proc::NormalizeDigital(
              image_proc::ApplySensor(ideal, sp, std::hash<std::string>{}(GeometryKey(c))),
              sp.bit_depth);
          ep.background = -1;
        }
        const auto prof = image_proc::ExtractStripe(img, ep, g.first_row, g.last_row);
        // Per column: the detected and the true row.
        std::vector<std::pair<int, std::pair<double, double>>> pairs;  // u -> (est, truth)
        for (int u = s.first_column; u <= s.last_column; ++u) {
          const cloud::TruthCrossing* t = nullptr;
          for (const auto& x : g.truth[u])
            if (x.flag == cloud::TruthFlag::kValid) t = &x;
          if (t) ++truth_valid;
          if (!prof[u].valid) {
            missed += t != nullptr;
            continue;
          }
          ++detected;
          if (!t || std::abs(prof[u].v - t->v) > 2) {
            ++bad;
            continue;
          }
          pairs.push_back({u, {prof[u].v, t->v}});
        }
        // Average over blocks of average_px columns by a straight-line fit (O'Gorman's averaging).
        const size_t L = static_cast<size_t>(c.average_px);
        for (size_t b = 0; b + L <= pairs.size(); b += L) {
          // The least-squares line through the block passes through its centroid, so its value at
          // the centre column is the mean of the estimates.
          double su = 0, sv = 0, st = 0;
          for (size_t i = b; i < b + L; ++i) {
            su += pairs[i].first;
            sv += pairs[i].second.first;
            st += pairs[i].second.second;
          }
          const double uc = su / L, v_fit = sv / L;
          const double v_true = st / L;  // the truth is straight over a block (planar target)
          err.push_back(v_fit - v_true);
          const auto p_est = cloud::TriangulatePixel(g.probe, 0, uc, v_fit);
          const auto p_true = cloud::TriangulatePixel(g.probe, 0, uc, v_true);
          if (p_est && p_true) err_mm.push_back((*p_est - *p_true).norm());
        }
      }
      r.samples = err.size();
      if (!err.empty()) {
        double sum = 0, sq = 0;
        std::vector<double> a;
        for (double e : err) sum += e, sq += e * e, a.push_back(std::abs(e));
        std::sort(a.begin(), a.end());
        r.bias_px = sum / err.size();
        r.rms_px = std::sqrt(sq / err.size());
        r.p99_px = a[std::min(a.size() - 1, static_cast<size_t>(std::ceil(0.99 * a.size())) - 1)];
        double sq_mm = 0;
        for (double e : err_mm) sq_mm += e * e;
        r.rms_mm = err_mm.empty() ? 0 : std::sqrt(sq_mm / err_mm.size());
      }
      r.false_rate = detected ? static_cast<double>(bad) / detected : 0;
      r.dropout_rate = truth_valid ? static_cast<double>(missed) / truth_valid : 0;
      rows.push_back(r);
    }
  }

  // Tables.
  std::ostringstream csv, md;
  csv << "extractor,noise,stripe_sigma_mm,slope_deg,albedo,skew_deg,average_px,samples,bias_px,rms_"
         "px,"
         "p99_px,false_rate,dropout_rate,rms_mm\n";
  for (const auto& r : rows) {
    const auto& c = r.condition;
    csv << std::setprecision(6) << r.extractor << ',' << c.noise << ',' << c.stripe_sigma_mm << ','
        << c.slope_deg << ',' << c.albedo << ',' << c.skew_deg << ',' << c.average_px << ','
        << r.samples << ',' << r.bias_px << ',' << r.rms_px << ',' << r.p99_px << ','
        << r.false_rate << ',' << r.dropout_rate << ',' << r.rms_mm << '\n';
  }
  std::ofstream(dir / "validation.csv") << csv.str();
  auto is_base_except = [&](const ValidateCondition& c, const std::string& axis) {
    const ValidateCondition& b = s.base;
    return (axis == "noise" || c.noise == b.noise) &&
           (axis == "stripe_sigma_mm" || c.stripe_sigma_mm == b.stripe_sigma_mm) &&
           (axis == "slope_deg" || c.slope_deg == b.slope_deg) &&
           (axis == "albedo" || c.albedo == b.albedo) &&
           (axis == "skew_deg" || c.skew_deg == b.skew_deg) &&
           (axis == "average_px" || c.average_px == b.average_px);
  };
  md << "# Stripe-extractor validation\n\nConfig `" << s.file.string() << "`: " << s.target.kind
     << " target at " << s.target.depth_mm << " mm, columns " << s.first_column << "-"
     << s.last_column << ", " << jobs.size() << " renders. Base condition: noise " << s.base.noise
     << ", stripe sigma " << s.base.stripe_sigma_mm << " mm, slope " << s.base.slope_deg
     << " deg, albedo " << s.base.albedo << ", skew " << s.base.skew_deg << " deg, averaging "
     << s.base.average_px << " px.\n";
  // Targets.
  const ValidateRow* best_clean = nullptr;
  const ValidateRow* best_default = nullptr;
  for (const auto& r : rows) {
    if (r.samples == 0) continue;
    if (is_base_except(r.condition, "noise") && r.condition.noise == "none" &&
        (!best_clean || r.rms_px < best_clean->rms_px))
      best_clean = &r;
    if (is_base_except(r.condition, "noise") && r.condition.noise == "industrial_cmos" &&
        (!best_default || r.rms_mm < best_default->rms_mm))
      best_default = &r;
  }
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
  // A section per swept axis (the base condition and each value of that axis); the base alone
  // if nothing is swept.
  std::vector<std::string> sections;
  for (const auto& axis : kAxes)
    if (s.sweeps.count(axis)) sections.push_back(axis);
  if (sections.empty()) sections.push_back(kAxes.front());
  for (const auto& axis : sections) {
    md << "\n## " << axis << "\n\n| extractor | " << axis
       << " | samples | bias px | rms px | p99 px | false | dropout | rms mm |\n"
       << "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const auto& r : rows) {
      if (!is_base_except(r.condition, axis)) continue;
      const auto& c = r.condition;
      const std::string value = axis == "noise"             ? c.noise
                                : axis == "stripe_sigma_mm" ? Str(c.stripe_sigma_mm)
                                : axis == "slope_deg"       ? Str(c.slope_deg)
                                : axis == "albedo"          ? Str(c.albedo)
                                : axis == "skew_deg"        ? Str(c.skew_deg)
                                                            : Str(c.average_px);
      md << "| " << r.extractor << " | " << value << " | " << r.samples << " | " << r.bias_px
         << " | " << r.rms_px << " | " << r.p99_px << " | " << r.false_rate << " | "
         << r.dropout_rate << " | " << r.rms_mm << " |\n";
    }
  }
  std::ofstream(dir / "validation.md") << md.str();

  // Plots: error against noise and against skew, one curve per extractor; O'Gorman's grid.
  auto plot_axis =
      [&](const std::string& axis, const std::string& file, const std::string& xlabel) {
        std::vector<PlotSeries> series;
        for (auto m : s.extractors) {
          PlotSeries ps;
          ps.label = image_proc::MethodName(m);
          for (const auto& r : rows) {
            if (r.extractor != ps.label || !is_base_except(r.condition, axis) || r.samples == 0)
              continue;
            const auto& c = r.condition;
            const double x = axis == "noise"
                                 ? std::find(kNoiseLevels.begin(), kNoiseLevels.end(), c.noise) -
                                       kNoiseLevels.begin()
                                 : c.skew_deg;
            ps.x.push_back(x);
            ps.y.push_back(r.rms_px);
          }
          std::vector<size_t> idx(ps.x.size());
          for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
          std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return ps.x[a] < ps.x[b]; });
          PlotSeries sorted{ps.label, {}, {}};
          for (size_t i : idx) sorted.x.push_back(ps.x[i]), sorted.y.push_back(ps.y[i]);
          series.push_back(sorted);
        }
        PlotSpec spec;
        spec.title = "Stripe error against " + axis;
        spec.x_label = xlabel;
        spec.y_label = "RMS stripe error (px, log)";
        spec.log_y = true;
        WriteLinePlot(series, spec, dir / file);
      };
  if (s.sweeps.count("noise"))
    plot_axis("noise", "error_vs_noise.png", "noise: 0 none, 1 low, 2 industrial_cmos, 3 high");
  if (s.sweeps.count("skew_deg"))
    plot_axis("skew_deg", "error_vs_skew.png", "skew of the stripe (deg)");
  if (s.grid.size() == 2) {
    for (auto m : s.extractors) {
      std::vector<PlotSeries> series;
      for (const auto& v1 : s.sweeps.at(s.grid[0])) {
        PlotSeries ps;
        ps.label = s.grid[0] + " " + v1;
        const ValidateCondition c1 = With(s.base, s.grid[0], v1);
        for (const auto& v2 : s.sweeps.at(s.grid[1])) {
          const ValidateCondition c = With(c1, s.grid[1], v2);
          for (const auto& r : rows)
            if (r.extractor == image_proc::MethodName(m) &&
                GeometryKey(r.condition) == GeometryKey(c) && r.condition.noise == c.noise &&
                r.condition.average_px == c.average_px && r.samples > 0) {
              ps.x.push_back(LoadYamlString(v2).AsDouble());
              ps.y.push_back(r.rms_px);
            }
        }
        series.push_back(ps);
      }
      PlotSpec spec;
      spec.title = image_proc::MethodName(m) + ": RMS error against " + s.grid[1];
      spec.x_label = s.grid[1];
      spec.y_label = "RMS stripe error (px, log)";
      spec.log_y = true;
      WriteLinePlot(series, spec, dir / ("grid_" + image_proc::MethodName(m) + ".png"));
    }
  }
  return rows;
}

}  // namespace povscan::pipeline
