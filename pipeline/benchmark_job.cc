#include "pipeline/benchmark_job.h"

#include <set>

#include "core/error.h"
#include "dataset/checksums.h"
#include "pipeline/dataset_job.h"
#include "pipeline/image_stream.h"
#include "pipeline/validate_job.h"

namespace povscan::pipeline {

namespace fs = std::filesystem;

namespace {

using dataset::LeaderEntry;
using dataset::LeaderRow;
using image_proc::ExtractorChoice;

// The suite's extractors and then the plug-ins, each name once.
std::vector<ExtractorChoice> Extractors(const dataset::BenchmarkSuite& suite,
                                        const BenchmarkOptions& o) {
  std::vector<ExtractorChoice> all = suite.extractors;
  std::set<std::string> names;
  for (const auto& x : all) names.insert(image_proc::ExtractorName(x));
  for (const auto& p : o.plugins) {
    POVSCAN_THROW_UNLESS(names.insert(image_proc::ExtractorName(p)).second,
                         "--extractor",
                         "'",
                         image_proc::ExtractorName(p),
                         "' is already in the suite");
    all.push_back(p);
  }
  return all;
}

LeaderRow FromValidateRow(const std::string& entry, const ValidateRow& v) {
  LeaderRow r;
  static_cast<cloud::StripeFigures&>(r) = v;
  r.entry = entry;
  r.extractor = v.extractor;
  return r;
}

std::string ConfigName(const dataset::BenchmarkSuite& suite, const fs::path& config) {
  return fs::relative(config, suite.file.parent_path()).generic_string();
}

// The planar sweep: validate's rows of the unaveraged conditions, pooled per extractor.
LeaderEntry PlanarEntry(const dataset::BenchmarkSuite& suite,
                        const std::vector<ExtractorChoice>& extractors,
                        const fs::path& dir,
                        const BenchmarkOptions& o,
                        std::vector<LeaderRow>* rows) {
  const dataset::BenchmarkEntry& e = *suite.planar;
  const fs::path sub = dir / e.name;
  ValidateOptions vo;
  vo.progress = o.progress;
  vo.limits = o.limits;
  vo.extractors = extractors;
  std::vector<std::string> files;
  vo.renders = &files;
  const std::vector<ValidateRow> vrows = RunValidation(e.config, sub, vo);
  for (const auto& x : extractors) {
    const std::string name = image_proc::ExtractorName(x);
    std::vector<LeaderRow> conditions;
    for (const ValidateRow& v : vrows)
      if (v.extractor == name && v.condition.average_px == 1)
        conditions.push_back(FromValidateRow(e.name, v));
    rows->push_back(dataset::PoolConditions(e.name, name, conditions));
  }
  const size_t images = files.size();
  fs::copy_file(e.config, sub / "validate.yaml", fs::copy_options::overwrite_existing);
  files.push_back("validate.yaml");
  return {e.name,
          "planar sweep",
          ConfigName(suite, e.config),
          dataset::WriteChecksums(sub, files),
          images};
}

// One scan dataset: rendered (or reused), then every extractor on its image files.
LeaderEntry ScanEntry(const dataset::BenchmarkSuite& suite,
                      const dataset::BenchmarkEntry& e,
                      const std::vector<ExtractorChoice>& extractors,
                      const fs::path& dir,
                      const BenchmarkOptions& o,
                      std::vector<LeaderRow>* rows) {
  const fs::path sub = dir / e.name;
  const SceneConfig config = LoadSceneConfig(e.config, o.limits);
  ScanOptions so;
  so.progress = o.progress;
  so.max_frames = e.max_frames;
  so.processes = o.processes;
  so.limits = o.limits;
  RunDataset(config, sub, so);
  const dataset::DatasetTruth truth = dataset::OpenDataset(sub);
  WorkBudget budget;
  budget.limits = o.limits;
  CheckWork(budget,
            WorkKind::kExtractions,
            static_cast<double>(truth.images.size() * extractors.size()),
            Str(suite.file.string(), " entry '", e.name, "' (images x extractors)"));
  for (const auto& x : extractors) {
    image_proc::ExtractorParams p = ExtractorFor(config, x.method);
    p.plugin = x.plugin;
    const auto profiles = dataset::ExtractDataset(sub, truth, p);
    rows->push_back(dataset::RowFromScore(
        e.name, image_proc::ExtractorName(x), dataset::ScoreProfiles(profiles, truth).all));
  }
  return {e.name,
          "scan",
          ConfigName(suite, e.config),
          dataset::WriteChecksums(
              sub, dataset::DatasetDataFiles(truth.images, truth.manifest.schema_version)),
          truth.images.size()};
}

}  // namespace

BenchmarkSummary RunBenchmark(const fs::path& suite_file,
                              const fs::path& dir,
                              const BenchmarkOptions& options) {
  const dataset::BenchmarkSuite suite = dataset::LoadBenchmarkSuite(suite_file);
  const std::vector<ExtractorChoice> extractors = Extractors(suite, options);
  fs::create_directories(dir);
  BenchmarkSummary s;
  if (suite.planar) s.entries.push_back(PlanarEntry(suite, extractors, dir, options, &s.rows));
  for (const auto& e : suite.scans)
    s.entries.push_back(ScanEntry(suite, e, extractors, dir, options, &s.rows));
  dataset::RankRows(&s.rows);
  dataset::WriteLeaderboard(s.entries, s.rows, dir);
  return s;
}

}  // namespace povscan::pipeline
