// make-parts, parts-study: random moulds as scene files, and the strategies compared on them.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "pipeline/files.h"
#include "pipeline/parts_job.h"

namespace povscan::apps {

namespace {

struct PartsArgs {
  std::string config, dir;
  bool predict{false}, tabulate{false};
  ScanFlags flags;
  CLI::App* sub{nullptr};
};

int RunMakeParts(const PartsArgs& a) {
  const auto scenes = pipeline::MakeParts(a.config, a.dir, ToWorkLimits(a.flags.limits));
  std::cout << "wrote " << scenes.size() << " parts into " << a.dir
            << " (part_NN/scene.yaml; parts.md lists their features)\n";
  return 0;
}

int RunPartsStudy(const PartsArgs& a) {
  pipeline::PartsStudyOptions o;
  o.mode = a.predict    ? pipeline::PartsStudyMode::kPredict
           : a.tabulate ? pipeline::PartsStudyMode::kTabulate
                        : pipeline::PartsStudyMode::kScan;
  o.scan = ToScanOptions(a.flags, *a.sub);
  std::cout << pipeline::RunPartsStudy(a.config, a.dir, o);
  std::cout << "wrote " << a.dir << "/parts_study.{csv,md}\n";
  return 0;
}

}  // namespace

void AddPartsCommands(Commands& commands) {
  auto m = std::make_shared<PartsArgs>();
  CLI::App* make = commands.Add("make-parts",
                                "Write random 2.5D moulds as scene files (docs/adaptive.md)",
                                [m] { return RunMakeParts(*m); });
  make->add_option("CONFIG", m->config, "Parts file (YAML: random_moulds: and scene:)")->required();
  make->add_option("-o,--out", m->dir, "Output folder")->required();
  AddLimitFlag(make, &m->flags.limits);

  auto s = std::make_shared<PartsArgs>();
  CLI::App* study =
      commands.Add("parts-study",
                   "compare-strategies on every random mould of CONFIG, against #18's targets",
                   [s] { return RunPartsStudy(*s); });
  s->sub = study;
  study->add_option("CONFIG", s->config, "Parts file (YAML: random_moulds: and scene:)")
      ->required();
  study->add_option("-o,--out", s->dir, "Output folder")->required();
  auto* predict = study->add_flag(
      "--predict", s->predict, "Predict every strategy on the exact geometry (no renders)");
  study
      ->add_flag("--tabulate",
                 s->tabulate,
                 "Only tabulate the strategies already run in DIR/part_NN/compare/ "
                 "(compare-strategies --only, or povscan slurm per part)")
      ->excludes(predict);
  study->add_option("-j,--processes", s->flags.processes, "povray processes at once")
      ->check(CLI::Range(1, 1024));
  study->add_flag("-q,--quiet", s->flags.quiet, "No progress");
  AddLimitFlag(study, &s->flags.limits);
}

}  // namespace povscan::apps
