#pragma once
// A scan rendered on a Slurm cluster (`povscan slurm CONFIG -o DIR --tasks N`): a job array with
// one task per shard (`povscan render CONFIG -o DIR/shards/K --shard K/N`), then the merge
// (`povscan reconstruct DIR/shards/0 ... -o DIR`) as a job that starts only when every task
// succeeded (--dependency=afterok). The scripts are written to DIR/slurm; with --submit povscan
// submits them, waits for the merge (sbatch --wait) and checks every job's final state.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// How the jobs are written.
struct SlurmJobOptions {
  std::filesystem::path config;  ///< The scene file (written into the scripts as an absolute path).
  std::filesystem::path dir;     ///< The merged scan folder; shards in DIR/shards/K, scripts in
                                 ///< DIR/slurm.
  int tasks{4};                  ///< N: array tasks, one shard each (at most the scan's frames).
  int throttle{0};               ///< At most this many tasks at once (--array=...%M); 0: no limit.
  std::optional<int>
      max_frames;  ///< The scan's --max-frames (also in render_args), to count frames.
  std::vector<std::string> render_args;  ///< More arguments for every task's `povscan render`.
  std::vector<std::string> merge_args;   ///< More arguments for the merge's `povscan reconstruct`.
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
/// be rendered in shards (adaptive).
SlurmJob WriteSlurmJob(const SceneConfig& config, const SlurmJobOptions& options);

/// What a submitted job did.
struct SlurmRun {
  std::string array_id, merge_id;  ///< Slurm's job ids.
  double wall_s{0};                ///< From submission to the merge's end.
};

/// Submits `job` (sbatch), says the array's job id on stderr, waits for the merge (sbatch --wait)
/// and checks with scontrol that every task and the merge completed. Throws Error naming the failed task and its log file, or saying
/// that sbatch cannot be run.
SlurmRun SubmitSlurmJob(const SlurmJob& job);

/// `arg` quoted for a POSIX shell ('...'), so that scripts pass it through unchanged.
std::string ShellQuote(const std::string& arg);

}  // namespace povscan::pipeline
