// slurm: a scan or a labelled dataset (one shard a task) or a comparison of strategies (one
// strategy a task) as a Slurm job array, and the merge as a dependent job.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/slurm_job.h"

namespace povscan::apps {

namespace {

struct SlurmArgs {
  std::string config, dir, work{"scan"};
  int tasks{0}, throttle{0};
  bool submit{false};
  std::vector<std::string> sbatch;
  ScanFlags flags;
  CLI::App* sub{nullptr};
};

// Each --limit as given, for every command of the job.
std::vector<std::string> LimitArgs(const ScanFlags& f) {
  std::vector<std::string> a;
  for (const auto& l : f.limits) a.insert(a.end(), {"--limit", l});
  return a;
}

// The render flags as given, for each task's command line (a comparison's tasks take only -j:
// each strategy scans every frame).
std::vector<std::string> RenderArgs(const ScanFlags& f, pipeline::SlurmWork work) {
  std::vector<std::string> a = LimitArgs(f);
  if (f.processes > 0) a.insert(a.end(), {"-j", Str(f.processes)});
  if (work == pipeline::SlurmWork::kCompareStrategies) return a;
  if (f.max_frames > 0) a.insert(a.end(), {"--max-frames", Str(f.max_frames)});
  if (f.full_frame) a.push_back("--full-frame");
  if (f.overview >= 0) a.insert(a.end(), {"--overview", Str(f.overview)});
  return a;
}

// The analysis flags as given, for the merge's `povscan reconstruct`.
std::vector<std::string> MergeArgs(const ScanFlags& f) {
  std::vector<std::string> a = LimitArgs(f);
  if (!f.extractor.empty()) {  // a plug-in by its absolute path: the job runs in another folder
    const auto e = image_proc::ParseExtractor(f.extractor, "--extractor");
    a.insert(a.end(), {"--extractor", e.plugin.empty() ? f.extractor : "plugin:" + e.plugin});
  }
  if (f.no_truth) a.push_back("--no-truth");
  return a;
}

int RunSlurm(const SlurmArgs& a) {
  const auto checked =
      ToScanOptions(a.flags, *a.sub);  // refuses bad flag values here, not in a task
  pipeline::SlurmJobOptions o;
  if (!ParseName(pipeline::SlurmWorkNames(), a.work, &o.work))
    throw Error(
        "--job",
        Str("unknown work '", a.work, "'; expected ", ListNames(pipeline::SlurmWorkNames())));
  const bool shards = o.work != pipeline::SlurmWork::kCompareStrategies;
  if (shards && a.sub->count("--tasks") == 0)
    throw Error("--tasks", "is required for a scan or a dataset: N shards of its frames");
  if (o.work == pipeline::SlurmWork::kDataset && a.flags.no_truth)
    throw Error("--no-truth", "a dataset is its ground truth");
  if (!shards && (!a.flags.extractor.empty() || a.flags.no_truth || a.flags.max_frames > 0 ||
                  a.flags.full_frame || a.flags.overview >= 0))
    throw Error("--job", "compare-strategies takes only -j, --limit, --tasks and the Slurm flags");
  o.config = a.config;
  o.dir = a.dir;
  o.tasks = a.tasks;
  o.throttle = a.throttle;
  o.max_frames = checked.max_frames;
  o.render_args = RenderArgs(a.flags, o.work);
  o.merge_args = shards ? MergeArgs(a.flags) : LimitArgs(a.flags);
  if (o.work == pipeline::SlurmWork::kDataset) {  // the scan's flags again: the same plan
    o.dataset_args = RenderArgs(a.flags, o.work);
    const auto m = MergeArgs(a.flags);
    o.dataset_args.insert(o.dataset_args.end(), m.begin(), m.end());
  }
  o.sbatch = a.sbatch;
  o.program = std::filesystem::read_symlink("/proc/self/exe");
  const auto job = pipeline::WriteSlurmJob(pipeline::LoadSceneConfig(a.config, checked.limits), o);
  std::cout << "wrote " << job.render_script.string() << " (" << job.tasks << " tasks"
            << (shards ? Str(", ", job.frames, " frames") : "") << "), "
            << job.merge_script.string() << " and " << job.submit_script.string() << "\n";
  if (!a.submit) {
    std::cout << "submit with: " << job.submit_script.string() << "\n";
    return 0;
  }
  const auto run = pipeline::SubmitSlurmJob(job);
  std::cout << "render array job " << run.array_id << " and merge job " << run.merge_id
            << " completed in " << run.wall_s << " s; wrote " << a.dir
            << (o.work == pipeline::SlurmWork::kScan      ? "/cloud.ply and report.json\n"
                : o.work == pipeline::SlurmWork::kDataset ? "/dataset.yaml and its files\n"
                                                          : "/strategies.{csv,md}\n");
  return 0;
}

}  // namespace

void AddClusterCommands(Commands& commands) {
  auto a = std::make_shared<SlurmArgs>();
  CLI::App* slurm = commands.Add(
      "slurm",
      "Write (and with --submit run) a Slurm job array rendering CONFIG in N shards (or comparing "
      "strategies, one a task), and the merge as a job that runs when every task succeeded",
      [a] { return RunSlurm(*a); });
  a->sub = slurm;
  slurm->add_option("CONFIG", a->config, "Scene file (YAML)")->required();
  slurm
      ->add_option("-o,--out",
                   a->dir,
                   "The merged scan folder (shards in DIR/shards/K, scripts "
                   "and logs in DIR/slurm)")
      ->required();
  slurm->add_option("--job",
                    a->work,
                    "The work: scan (N shards of the frames), dataset (the same, then povscan "
                    "dataset on the merge) or compare-strategies (one strategy a task)");
  slurm->add_option("--tasks",
                    a->tasks,
                    "N: array tasks, one shard of the frames each (a scan or dataset needs it; a "
                    "comparison has one task per strategy)");
  slurm->add_option("--throttle", a->throttle, "At most M tasks at once (--array=0-(N-1)%M)");
  slurm->add_flag("--submit", a->submit, "Submit with sbatch and wait until the merge has ended");
  slurm->add_option("--sbatch",
                    a->sbatch,
                    "One more #SBATCH option for both jobs, e.g. --sbatch=--partition=short "
                    "(repeatable)");
  AddRenderFlags(slurm, &a->flags);
  AddLimitFlag(slurm, &a->flags.limits);
  slurm->add_option("--extractor", a->flags.extractor, "The merge's stripe extractor");
  slurm->add_flag("--no-truth", a->flags.no_truth, "The merge skips the ground-truth comparison");
}

}  // namespace povscan::apps
