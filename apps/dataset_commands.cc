// dataset, score, benchmark.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/benchmark_job.h"
#include "pipeline/dataset_job.h"

namespace povscan::apps {

namespace {

struct DatasetArgs {
  std::string config, dir;
  ScanFlags flags;
  CLI::App* sub{nullptr};
};

struct BenchmarkArgs {
  std::string suite, dir;
  std::vector<std::string> plugins, limits;
  int processes{0};
  bool quiet{false};
};

int RunBenchmarkCommand(const BenchmarkArgs& a) {
  pipeline::BenchmarkOptions o;
  for (const auto& p : a.plugins) o.plugins.push_back(image_proc::ParseExtractor(p, "--extractor"));
  o.limits = ToWorkLimits(a.limits);
  o.progress = !a.quiet;
  if (a.processes > 0) o.processes = a.processes;
  const auto s = pipeline::RunBenchmark(a.suite, a.dir, o);
  for (const auto& e : s.entries)
    std::cout << e.name << " (" << e.kind << ", " << e.images << " images): sha256 " << e.sha256
              << "\n";
  std::cout.precision(4);
  for (const auto& r : s.rows)
    if (r.rank == 1)
      std::cout << "best on " << r.entry << ": " << r.extractor << " (RMS " << r.rms_mm << " mm, "
                << r.rms_px << " px)\n";
  std::cout << "wrote " << a.dir << "/leaderboard.{md,csv,json}\n";
  return 0;
}

struct ScoreArgs {
  std::string dir, profiles, cloud, out;
  double outlier_mm{0.5}, coverage_mm{0.5};
};

int RunScore(const ScoreArgs& a) {
  if (a.profiles.empty() == a.cloud.empty())
    throw Error("--profiles", "give exactly one of --profiles FILE.csv and --cloud FILE.ply");
  if (!(a.outlier_mm > 0)) throw Error("--outlier-mm", Str("must be > 0, got ", a.outlier_mm));
  if (!(a.coverage_mm > 0)) throw Error("--coverage-mm", Str("must be > 0, got ", a.coverage_mm));
  const std::string out = a.out.empty() ? a.dir : a.out;
  std::cout.precision(6);
  if (!a.profiles.empty()) {
    const auto s = pipeline::ScoreProfileFile(a.dir, a.profiles, out);
    std::cout << s.images << " images, " << s.columns << " columns: bias " << s.all.BiasPx()
              << " px, RMS " << s.all.RmsPx() << " px, p99 " << s.all.P99Px() << " px, RMS "
              << s.all.RmsMm() << " mm, false rate " << s.all.FalseRate() << ", dropout rate "
              << s.all.DropoutRate() << "\n";
  } else {
    const auto s = pipeline::ScoreCloudFile(a.dir, a.cloud, out, {a.outlier_mm, a.coverage_mm});
    std::cout << s.points << " points: RMS " << s.errors.rms_mm << " mm, p95 " << s.errors.p95_mm
              << " mm, max " << s.errors.max_mm << " mm, " << s.errors.outliers
              << " outliers, coverage " << s.Coverage() << "\n";
  }
  std::cout << "wrote " << out << "/score.json and " << out << "/score.md\n";
  return 0;
}

}  // namespace

void AddDatasetCommands(Commands& commands) {
  auto a = std::make_shared<DatasetArgs>();
  CLI::App* ds = commands.Add(
      "dataset", "Render CONFIG as scan does and write a labelled dataset (docs/dataset.md)", [a] {
        const auto options = ToScanOptions(a->flags, *a->sub);
        const auto config = pipeline::LoadSceneConfig(a->config, options.limits);
        const auto s = pipeline::RunDataset(config, a->dir, options);
        std::cout << s.scan.reconstruct.BriefReport() << "dataset: " << s.manifest.images
                  << " images, " << s.columns << " truth rows, " << s.crossings << " crossings, "
                  << s.ghosts << " expected ghosts -> " << a->dir << "/dataset.yaml\n";
        return 0;
      });
  a->sub = ds;
  ds->add_option("CONFIG", a->config, "Scene file (YAML)")->required();
  ds->add_option(
        "-o,--out", a->dir, "Output folder (a scan folder of CONFIG: its images are reused)")
      ->required();
  AddRenderFlags(ds, &a->flags);
  AddAnalysisFlags(ds, &a->flags);
  AddLimitFlag(ds, &a->flags.limits);

  auto b = std::make_shared<BenchmarkArgs>();
  CLI::App* bm = commands.Add("benchmark",
                              "Score every extractor of a suite file on its datasets: one "
                              "leaderboard with the datasets' SHA-256 (docs/benchmark.md)",
                              [b] { return RunBenchmarkCommand(*b); });
  bm->add_option("SUITE", b->suite, "Suite file (YAML), e.g. examples/benchmark.yaml")->required();
  bm->add_option("-o,--out", b->dir, "Output folder (a rerun reuses its images)")->required();
  bm->add_option("--extractor",
                 b->plugins,
                 "plugin:PATH.so: score this plug-in beside the suite's extractors (repeatable)");
  bm->add_option("-j,--processes", b->processes, "povray processes at once (default: the scene's)");
  bm->add_flag("-q,--quiet", b->quiet, "No progress");
  AddLimitFlag(bm, &b->limits);

  auto s = std::make_shared<ScoreArgs>();
  CLI::App* sc = commands.Add("score",
                              "Score stripe profiles or a cloud against a dataset's truth",
                              [s] { return RunScore(*s); });
  sc->add_option("DIR", s->dir, "A folder written by povscan dataset")->required();
  sc->add_option(
      "--profiles", s->profiles, "CSV: image,column,row[,valid][,confidence] (docs/dataset.md)");
  sc->add_option("--cloud", s->cloud, "PLY with x, y, z in the dataset's frame W");
  sc->add_option("-o,--out", s->out, "Where score.json and score.md go (default: DIR)");
  sc->add_option("--outlier-mm", s->outlier_mm, "Cloud: outlier threshold (default 0.5)");
  sc->add_option("--coverage-mm", s->coverage_mm, "Cloud: coverage radius (default 0.5)");
}

}  // namespace povscan::apps
