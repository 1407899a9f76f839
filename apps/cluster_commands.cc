// slurm: a scan as a Slurm job array (one shard a task) and the merge as a dependent job.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/slurm_job.h"

namespace povscan::apps {

namespace {

struct SlurmArgs {
  std::string config, dir;
  int tasks{0}, throttle{0};
  bool submit{false};
  std::vector<std::string> sbatch;
  ScanFlags flags;
  CLI::App* sub{nullptr};
};

// The render flags as given, for each task's `povscan render` command line.
std::vector<std::string> RenderArgs(const ScanFlags& f) {
  std::vector<std::string> a;
  if (f.processes > 0) a.insert(a.end(), {"-j", Str(f.processes)});
  if (f.max_frames > 0) a.insert(a.end(), {"--max-frames", Str(f.max_frames)});
  if (f.full_frame) a.push_back("--full-frame");
  if (f.overview >= 0) a.insert(a.end(), {"--overview", Str(f.overview)});
  return a;
}

// The analysis flags as given, for the merge's `povscan reconstruct`.
std::vector<std::string> MergeArgs(const ScanFlags& f) {
  std::vector<std::string> a;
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
  o.config = a.config;
  o.dir = a.dir;
  o.tasks = a.tasks;
  o.throttle = a.throttle;
  o.max_frames = checked.max_frames;
  o.render_args = RenderArgs(a.flags);
  o.merge_args = MergeArgs(a.flags);
  o.sbatch = a.sbatch;
  o.program = std::filesystem::read_symlink("/proc/self/exe");
  const auto job = pipeline::WriteSlurmJob(pipeline::LoadSceneConfig(a.config), o);
  std::cout << "wrote " << job.render_script.string() << " (" << job.tasks << " tasks, "
            << job.frames << " frames), " << job.merge_script.string() << " and "
            << job.submit_script.string() << "\n";
  if (!a.submit) {
    std::cout << "submit with: " << job.submit_script.string() << "\n";
    return 0;
  }
  const auto run = pipeline::SubmitSlurmJob(job);
  std::cout << "render array job " << run.array_id << " and merge job " << run.merge_id
            << " completed in " << run.wall_s << " s; wrote " << a.dir << "/cloud.ply and " << a.dir
            << "/report.json\n";
  return 0;
}

}  // namespace

void AddClusterCommands(Commands& commands) {
  auto a = std::make_shared<SlurmArgs>();
  CLI::App* slurm = commands.Add(
      "slurm",
      "Write (and with --submit run) a Slurm job array rendering CONFIG in N shards, and the "
      "merge as a job that runs when every task succeeded",
      [a] { return RunSlurm(*a); });
  a->sub = slurm;
  slurm->add_option("CONFIG", a->config, "Scene file (YAML)")->required();
  slurm
      ->add_option("-o,--out",
                   a->dir,
                   "The merged scan folder (shards in DIR/shards/K, scripts "
                   "and logs in DIR/slurm)")
      ->required();
  slurm->add_option("--tasks", a->tasks, "N: array tasks, one shard of the frames each")
      ->required();
  slurm->add_option("--throttle", a->throttle, "At most M tasks at once (--array=0-(N-1)%M)");
  slurm->add_flag("--submit", a->submit, "Submit with sbatch and wait until the merge has ended");
  slurm->add_option("--sbatch",
                    a->sbatch,
                    "One more #SBATCH option for both jobs, e.g. --sbatch=--partition=short "
                    "(repeatable)");
  AddRenderFlags(slurm, &a->flags);
  slurm->add_option("--extractor", a->flags.extractor, "The merge's stripe extractor");
  slurm->add_flag("--no-truth", a->flags.no_truth, "The merge skips the ground-truth comparison");
}

}  // namespace povscan::apps
