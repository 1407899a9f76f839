#include "pipeline/parts_job.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "core/stl_io.h"
#include "core/yaml_reader.h"
#include "parts/random_mould.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/files.h"
#include "pipeline/scene_config.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

namespace {

// The parts file: the ranges and the scene every part is scanned in.
struct PartsFile {
  parts::RandomMouldParams params;
  YAML::Node scene;  ///< `scene:`, its probe path made absolute.
  fs::path file;
};

PartsFile LoadPartsFile(const fs::path& file) {
  const YamlNode root = LoadYamlFile(file);
  YamlMap m(root);
  PartsFile p;
  p.file = file;
  p.params = parts::LoadRandomMouldParams(m.Need("random_moulds"));
  const YamlNode scene = m.Need("scene");
  m.Finish();
  POVSCAN_THROW_UNLESS(scene.IsMap(), scene.Source(), "must be a map of scene-file keys");
  POVSCAN_THROW_UNLESS(!scene.Child("workpiece").Defined(),
                       scene.Child("workpiece").Source(),
                       "each part sets its own workpiece; remove it");
  const YamlNode scan = scene.Child("scan");
  POVSCAN_THROW_UNLESS(scan.IsMap(), scene.Source(), "needs a 'scan:' map");
  POVSCAN_THROW_UNLESS(!scan.Child("region").Defined(),
                       scan.Child("region").Source(),
                       "each part sets its own scan region; remove it");
  p.scene = YAML::Clone(scene.raw());
  const YamlNode probe = scene.Child("probe");
  if (probe.Defined() && probe.IsScalar())
    p.scene["probe"] = fs::absolute(probe.AsPath()).lexically_normal().string();
  return p;
}

// A number as YAML text to 0.1 um (yaml-cpp would write 0.6 as 0.59999999999999998).
std::string Mm(double v) {
  std::string s = Str(std::fixed, std::setprecision(4), v);
  while (s.back() == '0') s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

YAML::Node Seq(std::initializer_list<double> v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(Mm(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// The part's `workpiece:`, its meshes written beside the scene as feature_KK.stl.
YAML::Node WorkpieceNode(const parts::RandomMould& m, const fs::path& part_dir) {
  YAML::Node w;
  w["albedo"] = Mm(0.6);
  YAML::Node list(YAML::NodeType::Sequence);
  YAML::Node box;
  box["box"]["min"] = Seq({m.plate.min.x(), m.plate.min.y(), m.plate.min.z()});
  box["box"]["max"] = Seq({m.plate.max.x(), m.plate.max.y(), m.plate.max.z()});
  list.push_back(box);
  for (size_t k = 0; k < m.meshes.size(); ++k) {
    const std::string name = Str("feature_", std::setw(2), std::setfill('0'), k, ".stl");
    WriteBinaryStl(m.meshes[k], part_dir / name);
    YAML::Node mesh;
    mesh["mesh"]["file"] = name;
    list.push_back(mesh);
  }
  w["parts"] = list;
  return w;
}

std::string PartName(int k, int count) {
  const int width = std::max(2, static_cast<int>(std::to_string(count - 1).size()));
  return Str("part_", std::setw(width), std::setfill('0'), k);
}

std::string PlateLine(const parts::RandomMould& m) {
  const Eigen::Vector3d s = m.plate.max - m.plate.min;
  return Str(std::fixed,
             std::setprecision(1),
             "plate ",
             s.x(),
             " x ",
             s.y(),
             " x ",
             s.z(),
             " mm; scan region ",
             m.region_max.x() - m.region_min.x(),
             " x ",
             m.region_max.y() - m.region_min.y(),
             " mm");
}

}  // namespace

std::vector<fs::path> MakeParts(const fs::path& parts_file,
                                const fs::path& dir,
                                const WorkLimits& limits) {
  const PartsFile pf = LoadPartsFile(parts_file);
  fs::create_directories(dir);
  std::ostringstream md;
  md << "# Random moulds\n\nFrom `" << parts_file.string() << "`: " << pf.params.count
     << " parts, seeds " << pf.params.seed << " to " << pf.params.seed + pf.params.count - 1
     << " (parts/random_mould.h).\n";
  std::vector<fs::path> scenes;
  for (int k = 0; k < pf.params.count; ++k) {
    const uint64_t seed = pf.params.seed + static_cast<uint64_t>(k);
    const parts::RandomMould m = parts::MakeRandomMould(pf.params, seed);
    const fs::path part_dir = dir / PartName(k, pf.params.count);
    fs::create_directories(part_dir);
    YAML::Node scene = YAML::Clone(pf.scene);
    scene["workpiece"] = WorkpieceNode(m, part_dir);
    scene["scan"]["region"]["min"] = Seq({m.region_min.x(), m.region_min.y()});
    scene["scan"]["region"]["max"] = Seq({m.region_max.x(), m.region_max.y()});
    std::ostringstream text;
    text << "# Random mould, seed " << seed << " (povscan make-parts " << parts_file.string()
         << "): " << PlateLine(m) << "\n";
    for (const auto& f : m.features) text << "#   " << f << "\n";
    YAML::Emitter out;
    out << scene;
    text << out.c_str() << "\n";
    WriteText(part_dir / "scene.yaml", text.str());
    try {
      LoadSceneConfig(part_dir / "scene.yaml", limits);  // a part is a scene like any other
    } catch (const Error& e) {
      throw Error(Str(parts_file.string(), " key 'scene'"), Str("as written to ", e.what()));
    }
    md << "\n## " << PartName(k, pf.params.count) << " (seed " << seed << ")\n\n- " << PlateLine(m)
       << "\n";
    for (const auto& f : m.features) md << "- " << f << "\n";
    scenes.push_back(part_dir / "scene.yaml");
  }
  WriteText(dir / "parts.md", md.str());
  return scenes;
}

namespace {

// min / median / max of `v` ("-" if empty).
std::string Spread(std::vector<double> v, int precision, double scale = 1) {
  if (v.empty()) return "-";
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return Str(FixedOrDash(scale * v.front(), precision),
             " / ",
             FixedOrDash(scale * median, precision),
             " / ",
             FixedOrDash(scale * v.back(), precision));
}

}  // namespace

namespace {

// The study's counts and spreads over its parts.
struct StudyTally {
  int coverage{0}, any{0}, any_vacuous{0}, along{0}, along_vacuous{0}, rms{0}, rms_known{0};
  int rms_every{0};
  std::vector<double> coverages, ratio_any, ratio_along, ratio_best;

  void Add(const StrategyVerdict& v) {
    coverage += v.CoverageHolds();
    any += v.TimeHoldsAny();
    any_vacuous += !v.cheapest_any;
    along += v.TimeHoldsAlong();
    along_vacuous += !v.cheapest_along;
    if (const auto ok = v.RmsHolds()) rms += *ok, ++rms_known;
    if (const auto ok = v.RmsHoldsEveryPoint()) rms_every += *ok;
    coverages.push_back(v.adaptive_coverage);
    if (v.cheapest_any) ratio_any.push_back(v.adaptive_time_s / v.cheapest_any->time_s);
    if (v.cheapest_along) ratio_along.push_back(v.adaptive_time_s / v.cheapest_along->time_s);
    if (v.best_raster) ratio_best.push_back(v.adaptive_time_s / v.best_raster->time_s);
  }

  std::string Summary(size_t n, bool predicted) const {
    std::ostringstream md;
    md << "\nTargets (#18), held on: C coverage >= 99.5 % and at least the best raster's: "
       << coverage << " of " << n
       << "; T time <= 1.0 x the cheapest raster reaching the adaptive coverage: " << any << " of "
       << n << " (" << any_vacuous << " of them because no raster reaches it)"
       << "; A time <= 0.7 x the cheapest such raster along the scene's pass direction: " << along
       << " of " << n << " (" << along_vacuous << " because none reaches it); ";
    if (predicted)
      md << "R RMS: not measured (predicted rows have no cloud).\n";
    else
      md << "R RMS <= that raster's (or the best-covering one's): " << rms << " of " << rms_known
         << " (over every merged adaptive point, before redundant ones are removed: " << rms_every
         << " of " << rms_known << ").\n";
    md << "\nmin / median / max over the parts: adaptive coverage " << Spread(coverages, 2, 100)
       << " %; time ratio to the cheapest raster reaching it " << Spread(ratio_any, 2) << " ("
       << ratio_any.size() << " parts where one does); along the scene's direction "
       << Spread(ratio_along, 2) << " (" << ratio_along.size()
       << " parts); to the best-covering raster " << Spread(ratio_best, 2) << ".\n";
    return md.str();
  }
};

std::string RasterCell(const std::optional<StrategyRow>& r) {
  return r ? Str(r->name, ", ", FixedOrDash(r->time_s, 2), " s") : std::string("none");
}

double Ratio(const StrategyVerdict& v, const std::optional<StrategyRow>& r) {
  return r ? v.adaptive_time_s / r->time_s : NAN;
}

}  // namespace

StrategyTables TabulatePartsStudy(const std::vector<PartResult>& parts, bool predicted) {
  std::ostringstream csv, md;
  csv << std::setprecision(10)
      << "part,adaptive_coverage,adaptive_time_s,adaptive_rms_mm,best_raster,best_raster_coverage,"
         "best_raster_time_s,cheapest_any,cheapest_any_time_s,time_ratio_any,cheapest_along,"
         "cheapest_along_time_s,time_ratio_along,rms_reference,rms_reference_mm,coverage_holds,"
         "time_any_holds,time_along_holds,rms_holds,adaptive_rms_every_point_mm\n";
  md << "| part | adaptive coverage | best raster | adaptive time (s) | cheapest raster reaching "
        "it "
        "| ratio | along the scene | ratio | RMS adaptive / raster (mm) | targets |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  StudyTally tally;
  for (const PartResult& p : parts) {
    const StrategyVerdict& v = p.verdict;
    const std::string name = p.scene.parent_path().filename().string();
    const double ref_rms = v.rms_reference ? v.rms_reference->rms : NAN;
    const std::optional<bool> rms_ok = v.RmsHolds();
    auto name_of = [](const std::optional<StrategyRow>& r) { return r ? r->name : ""; };
    auto time_of = [](const std::optional<StrategyRow>& r) { return r ? r->time_s : NAN; };
    csv << name << ',' << v.adaptive_coverage << ',' << v.adaptive_time_s << ',' << v.adaptive_rms
        << ',' << name_of(v.best_raster) << ',' << v.best_raster_coverage << ','
        << time_of(v.best_raster) << ',' << name_of(v.cheapest_any) << ','
        << time_of(v.cheapest_any) << ',' << Ratio(v, v.cheapest_any) << ','
        << name_of(v.cheapest_along) << ',' << time_of(v.cheapest_along) << ','
        << Ratio(v, v.cheapest_along) << ',' << name_of(v.rms_reference) << ',' << ref_rms << ','
        << v.CoverageHolds() << ',' << v.TimeHoldsAny() << ',' << v.TimeHoldsAlong() << ','
        << (rms_ok ? (*rms_ok ? "1" : "0") : "") << ',' << v.adaptive_rms_every_point << '\n';
    md << "| " << name << " | " << FixedOrDash(100 * v.adaptive_coverage, 2) << " % | "
       << FixedOrDash(100 * v.best_raster_coverage, 2) << " % | "
       << FixedOrDash(v.adaptive_time_s, 2) << " | " << RasterCell(v.cheapest_any) << " | "
       << FixedOrDash(Ratio(v, v.cheapest_any), 2) << " | " << RasterCell(v.cheapest_along) << " | "
       << FixedOrDash(Ratio(v, v.cheapest_along), 2) << " | " << FixedOrDash(v.adaptive_rms, 4)
       << " / " << FixedOrDash(ref_rms, 4) << " | " << (v.CoverageHolds() ? "C" : "-")
       << (v.TimeHoldsAny() ? "T" : "-") << (v.TimeHoldsAlong() ? "A" : "-")
       << (rms_ok ? (*rms_ok ? "R" : "-") : "") << " |\n";
    tally.Add(v);
  }
  md << tally.Summary(parts.size(), predicted);
  return {csv.str(), md.str()};
}

namespace {

std::string ProgressLine(const PartResult& p) {
  const StrategyVerdict& v = p.verdict;
  return Str("parts-study: ",
             p.scene.parent_path().filename().string(),
             ": adaptive ",
             FixedOrDash(100 * v.adaptive_coverage, 2),
             " % in ",
             FixedOrDash(v.adaptive_time_s, 2),
             " s; cheapest raster reaching it: ",
             v.cheapest_any
                 ? Str(v.cheapest_any->name, " ", FixedOrDash(v.cheapest_any->time_s, 2), " s")
                 : std::string("none"),
             "\n");
}

}  // namespace

std::string RunPartsStudy(const fs::path& parts_file,
                          const fs::path& dir,
                          const PartsStudyOptions& o) {
  const std::vector<fs::path> scenes = MakeParts(parts_file, dir, o.scan.limits);
  std::vector<SceneConfig> configs;
  for (const auto& s : scenes) {
    configs.push_back(LoadSceneConfig(s, o.scan.limits));
    CheckStrategies(configs.back());  // every part's work, before the first part renders
  }
  std::vector<PartResult> results;
  for (size_t i = 0; i < configs.size(); ++i) {
    const SceneConfig& c = configs[i];
    const fs::path out = scenes[i].parent_path() / "compare";
    std::vector<StrategyRow> rows;
    if (o.mode == PartsStudyMode::kPredict) {
      rows = PredictStrategies(c, out);
    } else {
      if (o.mode == PartsStudyMode::kScan) CompareStrategies(c, out, o.scan);
      rows = ReadStrategyRows(c, out);
    }
    results.push_back({scenes[i], JudgeStrategies(rows, c.scan.pass_direction)});
    if (o.scan.progress) std::cerr << ProgressLine(results.back());
  }
  const bool predicted = o.mode == PartsStudyMode::kPredict;
  const StrategyTables t = TabulatePartsStudy(results, predicted);
  const char* how =
      predicted ? "Predicted on each part's exact geometry (compare-strategies --predict).\n\n"
      : o.mode == PartsStudyMode::kScan
          ? "Scanned for real (compare-strategies).\n\n"
          : "Scanned for real, tabulated from each part's compare/ folder.\n\n";
  const std::string head = Str("# Strategies on ", results.size(), " random moulds\n\n", how);
  WriteText(dir / "parts_study.csv", t.csv);
  WriteText(dir / "parts_study.md", head + t.markdown);
  return head + t.markdown;
}

}  // namespace povscan::pipeline
