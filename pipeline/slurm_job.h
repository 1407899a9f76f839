#pragma once
// Work on a Slurm cluster as a job array, then a merge as a job that starts only when every task
// succeeded (--dependency=afterok):
// - a scan (`povscan slurm CONFIG -o DIR --tasks N`): one shard a task (`povscan render CONFIG
//   -o DIR/shards/K --shard K/N`), merged by `povscan reconstruct DIR/shards/0 ... -o DIR`;
// - a comparison of strategies (`--job compare-strategies`): one strategy a task
//   (`povscan compare-strategies CONFIG -o DIR --only NAME`), tabulated by `--tabulate`;
// - a labelled dataset (`--job dataset`): a scan's shards as above, merged, then `povscan dataset
//   CONFIG -o DIR` on the merged folder, which reuses every image and writes the answer key.
// The scripts are written to DIR/slurm; with --submit povscan submits them, waits for the merge
// (sbatch --wait) and checks every job's final state.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// The work a Slurm job does.
enum class SlurmWork {
  kScan,               ///< A scan's renders in shards, merged by `reconstruct`.
  kCompareStrategies,  ///< `compare-strategies`, one strategy a task, then `--tabulate`.
  kDataset,            ///< A scan's renders in shards, merged, then `dataset` on the merge.
};

/// The works' names for --job: scan, compare-strategies, dataset.
const EnumNames<SlurmWork>& SlurmWorkNames();

/// How the jobs are written.
struct SlurmJobOptions {
  SlurmWork work{SlurmWork::kScan};  ///< What the array's tasks do.
  std::filesystem::path config;  ///< The scene file (written into the scripts as an absolute path).
  std::filesystem::path dir;     ///< The merged scan folder; shards in DIR/shards/K, scripts in
                                 ///< DIR/slurm.
  int tasks{4};  ///< N: array tasks, one shard each (at most the scan's frames); a comparison has
                 ///< one task per strategy, and 0 here means that.
  int throttle{0};  ///< At most this many tasks at once (--array=...%M); 0: no limit.
  std::optional<int>
      max_frames;  ///< The scan's --max-frames (also in render_args), to count frames.
  std::vector<std::string> render_args;   ///< More arguments for every task's command.
  std::vector<std::string> merge_args;    ///< More arguments for the merge's command.
  std::vector<std::string> dataset_args;  ///< kDataset: more arguments for `povscan dataset`.
  std::vector<std::string> sbatch;  ///< More `#SBATCH` options for both jobs (--partition=p, ...).
  std::filesystem::path program;    ///< The povscan binary the jobs run (absolute).
};

/// The files WriteSlurmJob wrote.
struct SlurmJob {
  std::filesystem::path render_script;  ///< DIR/slurm/render.sbatch: the job array.
  std::filesystem::path merge_script;   ///< DIR/slurm/merge.sbatch: the merge.
  std::filesystem::path submit_script;  ///< DIR/slurm/submit.sh: both sbatch calls, by hand.
  std::filesystem::path log_dir;        ///< DIR/slurm: every job's output (render-A_K.out, ...).
  int tasks{0};                         ///< Array tasks.
  int frames{0};                        ///< Frames of the scan.
};

/// Plans `config` (to count its frames: N may not exceed them) and writes the scripts. Throws
/// Error naming --tasks or --throttle for a bad value, or the scene file for a scene that cannot
/// be rendered in shards (adaptive). A comparison takes no --tasks: it has one per strategy.
SlurmJob WriteSlurmJob(const SceneConfig& config, const SlurmJobOptions& options);

/// What a submitted job did.
struct SlurmRun {
  std::string array_id, merge_id;  ///< Slurm's job ids.
  double wall_s{0};                ///< From submission to the merge's end.
};

/// Submits `job` (sbatch), says the array's job id on stderr, waits for the merge (sbatch --wait)
/// and checks with scontrol that every task and the merge completed. Throws Error naming the failed
/// task and its log file, or saying that sbatch cannot be run.
SlurmRun SubmitSlurmJob(const SlurmJob& job);

/// `arg` quoted for a POSIX shell ('...'), so that scripts pass it through unchanged.
std::string ShellQuote(const std::string& arg);

}  // namespace povscan::pipeline
