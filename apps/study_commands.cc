// validate, material-study, plan, compare-strategies.

#include <fstream>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/files.h"
#include "pipeline/material_study.h"
#include "pipeline/validate_job.h"

namespace povscan::apps {

namespace {

struct StudyArgs {
  std::string config, dir, strategy, only;
  bool tabulate{false}, predict{false};
  std::vector<std::string> extractors;  ///< validate --extractor, repeatable
  ScanFlags flags;
  CLI::App* sub{nullptr};
};

int RunValidate(const StudyArgs& a) {
  pipeline::ValidateOptions o;
  o.progress = !a.flags.quiet;
  o.limits = ToWorkLimits(a.flags.limits);
  for (const auto& e : a.extractors)
    o.extra_extractors.push_back(image_proc::ParseExtractor(e, "--extractor"));
  if (!a.flags.shard.empty()) {
    o.shard = scene_gen::ParseShard(a.flags.shard, "--shard");
    pipeline::RunValidation(a.config, a.dir, o);
    std::cout << "rendered shard " << o.shard->Name() << " into " << a.dir
              << "/renders; run validate without --shard to score every render\n";
    return 0;
  }
  const auto rows = pipeline::RunValidation(a.config, a.dir, o);
  std::ifstream md(std::filesystem::path(a.dir) / "validation.md");
  std::string line;
  for (int i = 0; i < 12 && std::getline(md, line); ++i) std::cout << line << "\n";
  std::cout << "wrote " << a.dir << "/validation.{csv,md} and plots (" << rows.size() << " rows)\n";
  return 0;
}

int RunMaterialStudy(const StudyArgs& a) {
  pipeline::MaterialStudyOptions o;
  o.progress = !a.flags.quiet;
  o.limits = ToWorkLimits(a.flags.limits);
  if (a.flags.processes > 0) o.processes = a.flags.processes;
  for (const auto& e : a.extractors)
    o.extra_extractors.push_back(image_proc::ParseExtractor(e, "--extractor"));
  const auto rows = pipeline::RunMaterialStudy(a.config, a.dir, o);
  std::ifstream md(std::filesystem::path(a.dir) / "material_study.md");
  std::string line;
  for (int i = 0; i < 24 && std::getline(md, line); ++i) std::cout << line << "\n";
  std::cout << "wrote " << a.dir << "/material_study.{csv,md} and plots (" << rows.size()
            << " rows)\n";
  return 0;
}

int RunPlan(const StudyArgs& a) {
  robot::ScanPattern pattern{};
  if (!ParseName(robot::ScanPatternNames(), a.strategy, &pattern))
    throw Error("--strategy",
                Str("unknown strategy '",
                    a.strategy,
                    "'; expected ",
                    ListNames(robot::ScanPatternNames())));
  std::cout << pipeline::PlanOnly(
      pipeline::LoadSceneConfig(a.config, ToWorkLimits(a.flags.limits)), pattern, a.dir);
  return 0;
}

int RunCompare(const StudyArgs& a) {
  const auto options = ToScanOptions(a.flags, *a.sub);
  const auto config = pipeline::LoadSceneConfig(a.config, options.limits);
  if (a.predict) {
    pipeline::PredictStrategies(config, a.dir);
    std::cout << pipeline::ReadText(std::filesystem::path(a.dir) / "strategies.md");
    return 0;
  }
  if (!a.only.empty()) {
    const auto row = pipeline::RunStrategy(config, a.only, a.dir, options);
    std::cout << "wrote " << a.dir << "/" << row.name << " (coverage " << row.coverage << ", time "
              << row.time_s << " s); tabulate with --tabulate\n";
    return 0;
  }
  std::cout << (a.tabulate ? pipeline::TabulateStrategies(config, a.dir, options)
                           : pipeline::CompareStrategies(config, a.dir, options));
  return 0;
}

// povscan material-study CONFIG -o DIR [-j N] [-q] [--extractor X] [--limit KIND=N].
void AddMaterialStudyCommand(Commands& commands) {
  auto ms = std::make_shared<StudyArgs>();
  CLI::App* study = commands.Add(
      "material-study",
      "Every extractor, plain and robust, against specular strength, roughness, reflection and "
      "wall angle (docs/material_study.md)",
      [ms] { return RunMaterialStudy(*ms); });
  study->add_option("CONFIG", ms->config, "Study file (YAML, a 'material_study:' block)")
      ->required();
  study->add_option("-o,--out", ms->dir, "Output folder")->required();
  study->add_option("-j,--processes", ms->flags.processes, "povray processes at once")
      ->check(CLI::Range(1, 1024));
  study->add_flag("-q,--quiet", ms->flags.quiet, "No progress lines");
  study
      ->add_option("--extractor",
                   ms->extractors,
                   "Also score this extractor (a name, or plugin:PATH.so) beside the file's; "
                   "repeatable")
      ->allow_extra_args(false);
  AddLimitFlag(study, &ms->flags.limits);
}

}  // namespace

void AddStudyCommands(Commands& commands) {
  auto v = std::make_shared<StudyArgs>();
  CLI::App* validate = commands.Add("validate",
                                    "Compare stripe extractors with the exact truth over a sweep",
                                    [v] { return RunValidate(*v); });
  validate->add_option("CONFIG", v->config, "Validation file (YAML, a 'validate:' block)")
      ->required();
  validate->add_option("-o,--out", v->dir, "Output folder")->required();
  validate->add_flag("-q,--quiet", v->flags.quiet, "No progress lines");
  validate
      ->add_option("--extractor",
                   v->extractors,
                   "Also score this extractor (a name, or plugin:PATH.so, docs/plugins.md) "
                   "beside the file's validate.extractors; repeatable")
      ->allow_extra_args(false);  // one value each time: `--extractor X CONFIG` keeps CONFIG
  validate->add_option("--shard",
                       v->flags.shard,
                       "K/N: only render shard K (0-based) of N of the sweep's images; a run "
                       "without --shard then scores them all (povscan slurm --job validate)");
  AddLimitFlag(validate, &v->flags.limits);

  AddMaterialStudyCommand(commands);

  auto p = std::make_shared<StudyArgs>();
  CLI::App* plan = commands.Add(
      "plan", "Plan a scan without rendering; predict its coverage with the exact geometry", [p] {
        return RunPlan(*p);
      });
  plan->add_option("CONFIG", p->config, "Scene file (YAML)")->required();
  plan->add_option("--strategy", p->strategy, ListNames(robot::ScanPatternNames()))->required();
  plan->add_option("-o,--out", p->dir, "Output folder (plan.yaml, plan_report.json)")->required();
  AddLimitFlag(plan, &p->flags.limits);

  auto c = std::make_shared<StudyArgs>();
  CLI::App* compare = commands.Add("compare-strategies",
                                   "Scan CONFIG with rasters, the spiral and the adaptive strategy",
                                   [c] { return RunCompare(*c); });
  c->sub = compare;
  compare->add_option("CONFIG", c->config, "Scene file (YAML)")->required();
  compare->add_option("-o,--out", c->dir, "Output folder")->required();
  compare->add_option("-j,--processes", c->flags.processes, "povray processes at once");
  compare->add_flag("-q,--quiet", c->flags.quiet, "No progress");
  auto* only = compare->add_option(
      "--only", c->only, "Run only this strategy into DIR/NAME (one Slurm task; see --tabulate)");
  auto* tabulate =
      compare
          ->add_flag("--tabulate", c->tabulate, "Only tabulate the strategies already run in DIR")
          ->excludes(only);
  compare
      ->add_flag("--predict",
                 c->predict,
                 "Predict every strategy on the exact geometry instead (no renders; coverage of "
                 "the planning grid, no RMS)")
      ->excludes(only)
      ->excludes(tabulate);
  AddLimitFlag(compare, &c->flags.limits);
}

}  // namespace povscan::apps
