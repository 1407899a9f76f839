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
  POVSCAN_THROW_UNLESS(scan.Defined() && scan.IsMap(), scene.Source(), "needs a 'scan:' map");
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

std::string FeatureFile(size_t k) {
  return Str("feature_", std::setw(2), std::setfill('0'), k, ".stl");
}

// The part's `workpiece:`: the plate, and each mesh from feature_KK.stl beside the scene.
YAML::Node WorkpieceNode(const parts::RandomMould& m) {
  YAML::Node w;
  w["albedo"] = Mm(0.6);
  YAML::Node list(YAML::NodeType::Sequence);
  YAML::Node box;
  box["box"]["min"] = Seq({m.plate.min.x(), m.plate.min.y(), m.plate.min.z()});
  box["box"]["max"] = Seq({m.plate.max.x(), m.plate.max.y(), m.plate.max.z()});
  list.push_back(box);
  for (size_t k = 0; k < m.meshes.size(); ++k) {
    YAML::Node mesh;
    mesh["mesh"]["file"] = FeatureFile(k);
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

namespace {

// One part as it is written: its scene text (below the first line, which names the parts file)
// and its meshes.
struct DrawnPart {
  std::string name, first_line, body;
  parts::RandomMould mould;
};

DrawnPart DrawPart(const PartsFile& pf, int k) {
  DrawnPart d;
  const uint64_t seed = pf.params.seed + static_cast<uint64_t>(k);
  d.mould = parts::MakeRandomMould(pf.params, seed);
  d.name = PartName(k, pf.params.count);
  YAML::Node scene = YAML::Clone(pf.scene);
  scene["workpiece"] = WorkpieceNode(d.mould);
  scene["scan"]["region"]["min"] = Seq({d.mould.region_min.x(), d.mould.region_min.y()});
  scene["scan"]["region"]["max"] = Seq({d.mould.region_max.x(), d.mould.region_max.y()});
  d.first_line = Str("# Random mould (povscan make-parts ", pf.file.string(), ")\n");
  std::ostringstream text;
  text << "# seed " << seed << ": " << PlateLine(d.mould) << "\n";
  for (const auto& f : d.mould.features) text << "#   " << f << "\n";
  YAML::Emitter out;
  out << scene;
  text << out.c_str() << "\n";
  d.body = text.str();
  return d;
}

// Throws Error unless DIR/NAME/scene.yaml is absent (if `may_be_absent`) or holds this part.
void CheckSamePart(const DrawnPart& d,
                   const fs::path& dir,
                   const PartsFile& pf,
                   bool may_be_absent) {
  const fs::path file = dir / d.name / "scene.yaml";
  if (!fs::exists(file)) {
    POVSCAN_THROW_UNLESS(may_be_absent,
                         file.string(),
                         "no such part: make it first (povscan make-parts ",
                         pf.file.string(),
                         " -o ",
                         dir.string(),
                         ")");
    return;
  }
  const std::string text = ReadText(file);
  const size_t eol = text.find('\n');
  POVSCAN_THROW_UNLESS(eol != std::string::npos && text.substr(eol + 1) == d.body,
                       file.string(),
                       "holds another part than ",
                       pf.file.string(),
                       " draws there: write to another folder (-o), or remove it");
}

}  // namespace

std::vector<fs::path> MakeParts(const fs::path& parts_file,
                                const fs::path& dir,
                                const WorkLimits& limits) {
  const PartsFile pf = LoadPartsFile(parts_file);
  std::vector<DrawnPart> drawn;
  for (int k = 0; k < pf.params.count; ++k) {
    drawn.push_back(DrawPart(pf, k));
    CheckSamePart(drawn.back(), dir, pf, true);  // before anything is written
  }
  fs::create_directories(dir);
  std::ostringstream md;
  md << "# Random moulds\n\nFrom `" << parts_file.string() << "`: " << pf.params.count
     << (pf.params.count == 1 ? " part" : " parts") << ", seeds " << pf.params.seed << " to "
     << pf.params.seed + pf.params.count - 1 << " (parts/random_mould.h).\n";
  std::vector<fs::path> scenes;
  for (const DrawnPart& d : drawn) {
    const fs::path part_dir = dir / d.name;
    fs::create_directories(part_dir);
    for (size_t k = 0; k < d.mould.meshes.size(); ++k)
      WriteBinaryStl(d.mould.meshes[k], part_dir / FeatureFile(k));
    WriteText(part_dir / "scene.yaml", d.first_line + d.body);
    try {
      LoadSceneConfig(part_dir / "scene.yaml", limits);  // a part is a scene like any other
    } catch (const Error& e) {
      throw Error(Str(parts_file.string(), " key 'scene'"), Str("as written to ", e.what()));
    }
    md << "\n## " << d.name << " (seed " << d.mould.seed << ")\n\n- " << PlateLine(d.mould) << "\n";
    for (const auto& f : d.mould.features) md << "- " << f << "\n";
    scenes.push_back(part_dir / "scene.yaml");
  }
  WriteText(dir / "parts.md", md.str());
  return scenes;
}

std::vector<fs::path> FindParts(const fs::path& parts_file, const fs::path& dir) {
  const PartsFile pf = LoadPartsFile(parts_file);
  std::vector<fs::path> scenes;
  for (int k = 0; k < pf.params.count; ++k) {
    const DrawnPart d = DrawPart(pf, k);
    CheckSamePart(d, dir, pf, false);
    scenes.push_back(dir / d.name / "scene.yaml");
  }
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

std::string Parts(size_t n) { return Str(n, n == 1 ? " part" : " parts"); }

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
       << Parts(ratio_any.size()) << " where one does); along the scene's direction "
       << Spread(ratio_along, 2) << " (" << Parts(ratio_along.size())
       << "); to the best-covering raster " << Spread(ratio_best, 2) << ".\n";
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
         "time_any_holds,time_along_holds,rms_holds,adaptive_rms_every_point_mm,"
         "time_any_vacuous,time_along_vacuous,time_ratio_best\n";
  md << "Targets: C coverage >= 99.5 % and at least the best raster's; T time <= 1.0 x the "
        "cheapest raster reaching the adaptive coverage (either direction); A time <= 0.7 x the "
        "cheapest such raster along the scene's pass direction; R RMS <= that raster's (or the "
        "best-covering one's; scanned rows only). Lower-case t, a: held only because no raster "
        "reaches the adaptive coverage; - not held.\n\n"
     << "| part | adaptive coverage | best raster | adaptive time (s) | cheapest raster reaching "
        "it "
        "| ratio | along the scene | ratio | ratio to the best raster | RMS adaptive / raster (mm) "
        "| targets |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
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
        << (rms_ok ? (*rms_ok ? "1" : "0") : "") << ',' << v.adaptive_rms_every_point << ','
        << !v.cheapest_any << ',' << !v.cheapest_along << ',' << Ratio(v, v.best_raster) << '\n';
    md << "| " << name << " | " << FixedOrDash(100 * v.adaptive_coverage, 2) << " % | "
       << FixedOrDash(100 * v.best_raster_coverage, 2) << " % | "
       << FixedOrDash(v.adaptive_time_s, 2) << " | " << RasterCell(v.cheapest_any) << " | "
       << FixedOrDash(Ratio(v, v.cheapest_any), 2) << " | " << RasterCell(v.cheapest_along) << " | "
       << FixedOrDash(Ratio(v, v.cheapest_along), 2) << " | "
       << FixedOrDash(Ratio(v, v.best_raster), 2) << " | " << FixedOrDash(v.adaptive_rms, 4)
       << " / " << FixedOrDash(ref_rms, 4) << " | " << (v.CoverageHolds() ? "C" : "-")
       << (!v.TimeHoldsAny() ? "-"
           : v.cheapest_any  ? "T"
                             : "t")
       << (!v.TimeHoldsAlong() ? "-"
           : v.cheapest_along  ? "A"
                               : "a")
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
  // --tabulate writes nothing but the tables: the parts must be there, and be this file's.
  const std::vector<fs::path> scenes = o.mode == PartsStudyMode::kTabulate
                                           ? FindParts(parts_file, dir)
                                           : MakeParts(parts_file, dir, o.scan.limits);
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
  const std::string head = Str("# Strategies on ",
                               results.size(),
                               results.size() == 1 ? " random mould\n\n" : " random moulds\n\n",
                               how);
  WriteText(dir / "parts_study.csv", t.csv);
  WriteText(dir / "parts_study.md", head + t.markdown);
  return head + t.markdown;
}

}  // namespace povscan::pipeline
