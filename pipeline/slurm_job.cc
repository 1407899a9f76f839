#include "pipeline/slurm_job.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/stop_signals.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/files.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

const EnumNames<SlurmWork>& SlurmWorkNames() {
  static const EnumNames<SlurmWork> names = {{"scan", SlurmWork::kScan},
                                             {"compare-strategies", SlurmWork::kCompareStrategies},
                                             {"dataset", SlurmWork::kDataset},
                                             {"validate", SlurmWork::kValidate},
                                             {"calibrate", SlurmWork::kCalibrate}};
  return names;
}

std::string ShellQuote(const std::string& arg) {
  std::string q = "'";
  for (char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

std::string JoinQuoted(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += " " + ShellQuote(a);
  return s;
}

std::string SbatchLines(const std::vector<std::string>& options) {
  std::string s;
  for (const auto& o : options) s += "#SBATCH " + o + "\n";
  return s;
}

// The array's #SBATCH lines and the task index K.
std::string ArrayHeader(const SlurmJobOptions& o, const fs::path& logs, const std::string& what) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by 'povscan slurm': " << what << "\n"
    << "#SBATCH --job-name=povscan-render\n"
    << "#SBATCH --array=0-" << o.tasks - 1 << (o.throttle > 0 ? Str("%", o.throttle) : "") << "\n"
    << "#SBATCH --output=" << (logs / "render-%A_%a.out").string() << "\n"
    << SbatchLines(o.sbatch) << "set -euo pipefail\n"
    << "K=${SLURM_ARRAY_TASK_ID:?run this script with sbatch: it is a job array}\n";
  return s.str();
}

std::string RenderScript(const SlurmJobOptions& o, const fs::path& dir, const fs::path& logs) {
  std::ostringstream s;
  s << ArrayHeader(o,
                   logs,
                   Str("task K of this array renders shard K/",
                       o.tasks,
                       " of\n# ",
                       o.config.string(),
                       " into ",
                       (dir / "shards").string(),
                       "/K."))
    << "exec " << ShellQuote(o.program.string()) << " render " << ShellQuote(o.config.string())
    << " -o " << ShellQuote((dir / "shards").string() + "/") << "\"$K\" --shard \"$K/" << o.tasks
    << "\" -q" << JoinQuoted(o.render_args) << "\n";
  return s.str();
}

// `povscan validate` or `calibrate` for a job of those works.
const char* ShardedCommand(SlurmWork work) {
  return work == SlurmWork::kValidate ? "validate" : "calibrate";
}

// Task K renders shard K of a sweep's or a calibration's images into DIR.
std::string RenderShardsScript(const SlurmJobOptions& o,
                               const fs::path& dir,
                               const fs::path& logs) {
  std::ostringstream s;
  s << ArrayHeader(o,
                   logs,
                   Str("task K of this array renders shard K/",
                       o.tasks,
                       " of the images of\n# ",
                       o.config.string(),
                       " into ",
                       dir.string(),
                       "."))
    << "exec " << ShellQuote(o.program.string()) << " " << ShardedCommand(o.work) << " "
    << ShellQuote(o.config.string()) << " -o " << ShellQuote(dir.string()) << " --shard \"$K/"
    << o.tasks << "\" -q" << JoinQuoted(o.render_args) << "\n";
  return s.str();
}

// Task K runs strategy K of `names` into DIR/NAME.
std::string CompareScript(const SlurmJobOptions& o,
                          const std::vector<std::string>& names,
                          const fs::path& dir,
                          const fs::path& logs) {
  std::ostringstream s;
  s << ArrayHeader(o,
                   logs,
                   Str("task K of this array scans ",
                       o.config.string(),
                       "\n# with strategy K of the comparison, into ",
                       dir.string(),
                       "/NAME."))
    << "NAMES=(" << JoinQuoted(names) << " )\n"
    << "exec " << ShellQuote(o.program.string()) << " compare-strategies "
    << ShellQuote(o.config.string()) << " -o " << ShellQuote(dir.string())
    << " --only \"${NAMES[$K]}\" -q" << JoinQuoted(o.render_args) << "\n";
  return s.str();
}

std::string MergeScript(const SlurmJobOptions& o, const fs::path& dir, const fs::path& logs) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by 'povscan slurm': merges the " << o.tasks
    << (o.work == SlurmWork::kCompareStrategies ? " strategies' rows in "
        : o.work == SlurmWork::kValidate || o.work == SlurmWork::kCalibrate
            ? " shards of renders in "
            : " shards into ")
    << dir.string() << (o.work == SlurmWork::kDataset ? " and writes its dataset" : "") << "\n"
    << "# (submit it with --dependency=afterok:ARRAY_JOB_ID, as submit.sh does).\n"
    << "#SBATCH --job-name=povscan-merge\n"
    << "#SBATCH --output=" << (logs / "merge-%j.out").string() << "\n"
    << "#SBATCH --kill-on-invalid-dep=yes\n"
    << SbatchLines(o.sbatch) << "set -euo pipefail\n"
    << (o.work == SlurmWork::kDataset ? "" : "exec ") << ShellQuote(o.program.string());
  if (o.work == SlurmWork::kCompareStrategies) {
    s << " compare-strategies " << ShellQuote(o.config.string()) << " -o "
      << ShellQuote(dir.string()) << " --tabulate";
  } else if (o.work == SlurmWork::kValidate || o.work == SlurmWork::kCalibrate) {
    s << " " << ShardedCommand(o.work) << " " << ShellQuote(o.config.string()) << " -o "
      << ShellQuote(dir.string());
  } else {
    s << " reconstruct";
    for (int k = 0; k < o.tasks; ++k) s << " " << ShellQuote((dir / "shards" / Str(k)).string());
    s << " -o " << ShellQuote(dir.string());
  }
  s << " -q" << JoinQuoted(o.merge_args) << "\n";
  if (o.work == SlurmWork::kDataset)  // reuses every merged image: only the answer key is new
    s << "exec " << ShellQuote(o.program.string()) << " dataset " << ShellQuote(o.config.string())
      << " -o " << ShellQuote(dir.string()) << " -q" << JoinQuoted(o.dataset_args) << "\n";
  return s.str();
}

std::string SubmitScript() {
  return "#!/bin/sh\n"
         "# Written by 'povscan slurm': submits the render array, then the merge once every task\n"
         "# succeeded. Add --wait to the second sbatch to wait for the merge.\n"
         "set -eu\n"
         "cd \"$(dirname \"$0\")\"\n"
         "array=$(sbatch --parsable render.sbatch)\n"
         "array=${array%%;*}\n"
         "echo \"render array: job $array\"\n"
         "sbatch --parsable --dependency=afterok:\"$array\" merge.sbatch\n";
}

void WriteScript(const fs::path& file, const std::string& text) {
  WriteFileAtomically(file, text);
  fs::permissions(file,
                  fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

// Runs `command` through the shell, in a process group of its own; its stdout, and its exit
// status in *status. With `on_stop`, a SIGINT or SIGTERM (StopSignals) ends the wait: `on_stop`
// gets the output so far (to cancel what the command waits for), then the command's group is sent
// SIGTERM. Without it, the command runs to its end.
std::string Run(const std::string& command,
                int* status,
                const std::function<void(const std::string&)>& on_stop = {}) {
  int fds[2];
  POVSCAN_THROW_UNLESS(pipe2(fds, O_CLOEXEC) == 0, "--submit", "cannot run '", command, "'");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = -1;
  const int spawned =
      posix_spawn(&pid, "/bin/sh", &actions, &attr, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  close(fds[1]);
  if (spawned != 0) close(fds[0]);
  POVSCAN_THROW_UNLESS(spawned == 0, "--submit", "cannot run '", command, "'");
  std::string out;
  char buf[4096];
  for (;;) {
    const ssize_t n = read(fds[0], buf, sizeof(buf));
    if (n > 0) out.append(buf, static_cast<size_t>(n));
    if (n == 0 || (n < 0 && errno != EINTR) || (on_stop && StopSignals::Received())) break;
  }
  close(fds[0]);
  if (on_stop && StopSignals::Received()) {
    on_stop(out);
    kill(-pid, SIGTERM);
  }
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  *status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  return out;
}

// The job id sbatch --parsable printed ("123" or "123;cluster").
std::string JobId(const std::string& out, const std::string& command, int status) {
  std::string id = out.substr(0, out.find_first_of(";\n"));
  POVSCAN_THROW_UNLESS(
      status == 0 && !id.empty() && id.find_first_not_of("0123456789") == std::string::npos,
      "--submit",
      "'",
      command,
      "' failed (exit ",
      status,
      status == 127 ? ": no sbatch; is Slurm installed? scripts/slurm_local.sh starts one" : "",
      ")");
  return id;
}

// "Key=value" fields of one `scontrol -o show job` line.
std::string Field(const std::string& line, const std::string& key) {
  std::istringstream in(line);
  for (std::string t; in >> t;)
    if (t.rfind(key + "=", 0) == 0) return t.substr(key.size() + 1);
  return "";
}

// Throws Error unless every job of `id` (an array's tasks, or one job) COMPLETED.
void CheckCompleted(const std::string& id, const std::string& what, const fs::path& log_dir) {
  int status = 0;
  const std::string out = Run("scontrol -o show job " + id, &status);
  POVSCAN_THROW_UNLESS(status == 0,
                       "--submit",
                       "scontrol cannot show job ",
                       id,
                       " (",
                       what,
                       "); see the logs in ",
                       log_dir.string());
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const std::string state = Field(line, "JobState");
    if (state == "COMPLETED") continue;
    const std::string task = Field(line, "ArrayTaskId");
    throw Error("--submit",
                Str(what,
                    task.empty() ? "" : Str(" task ", task),
                    " (job ",
                    Field(line, "JobId"),
                    ") ended ",
                    state,
                    " (exit ",
                    Field(line, "ExitCode"),
                    "); its output: ",
                    Field(line, "StdOut")));
  }
}

}  // namespace

namespace {

// The array's tasks: N shards of the scan's frames (at most one per frame).
int ScanTasks(const SceneConfig& c, const SlurmJobOptions& o, int* frames) {
  POVSCAN_THROW_UNLESS(o.tasks >= 1, "--tasks", "must be >= 1, got ", o.tasks);
  const RayCaster truth(c.workpiece);
  *frames = static_cast<int>(PlanFor(c, truth, std::nullopt, o.max_frames).frames.size());
  POVSCAN_THROW_UNLESS(o.tasks <= *frames,
                       "--tasks",
                       o.tasks,
                       " tasks for a scan of ",
                       *frames,
                       " frames: a task renders at least one frame, so use at most ",
                       *frames);
  return o.tasks;
}

// Writes the three scripts of `job` (its tasks set) into DIR/slurm.
void WriteScripts(const SlurmJobOptions& o, const std::vector<std::string>& names, SlurmJob* job) {
  SlurmJobOptions abs = o;
  abs.tasks = job->tasks;
  abs.config = fs::absolute(o.config);
  const fs::path dir = fs::absolute(o.dir);
  job->log_dir = dir / "slurm";
  fs::create_directories(job->log_dir);
  job->render_script = job->log_dir / "render.sbatch";
  job->merge_script = job->log_dir / "merge.sbatch";
  job->submit_script = job->log_dir / "submit.sh";
  if (o.work == SlurmWork::kCompareStrategies) {
    WriteScript(job->render_script, CompareScript(abs, names, dir, job->log_dir));
  } else if (o.work == SlurmWork::kValidate || o.work == SlurmWork::kCalibrate) {
    WriteScript(job->render_script, RenderShardsScript(abs, dir, job->log_dir));
  } else {
    fs::create_directories(dir / "shards");
    WriteScript(job->render_script, RenderScript(abs, dir, job->log_dir));
  }
  WriteScript(job->merge_script, MergeScript(abs, dir, job->log_dir));
  WriteScript(job->submit_script, SubmitScript());
}

}  // namespace

SlurmJob WriteSlurmJob(const SceneConfig& c, const SlurmJobOptions& o) {
  POVSCAN_THROW_UNLESS(o.work != SlurmWork::kValidate && o.work != SlurmWork::kCalibrate,
                       "--job",
                       "a sweep or a calibration is written by WriteSlurmRenderShardsJob");
  POVSCAN_THROW_UNLESS(
      o.throttle >= 0, "--throttle", "must be >= 0 (0: no limit), got ", o.throttle);
  SlurmJob job;
  const std::vector<std::string> names =
      o.work == SlurmWork::kCompareStrategies ? StrategyNames(c) : std::vector<std::string>{};
  if (o.work == SlurmWork::kCompareStrategies) {
    POVSCAN_THROW_UNLESS(o.tasks == 0 || o.tasks == static_cast<int>(names.size()),
                         "--tasks",
                         o.tasks,
                         ": a comparison has one task per strategy, ",
                         names.size());
    job.tasks = static_cast<int>(names.size());
  } else {
    job.tasks = ScanTasks(c, o, &job.frames);
  }
  WriteScripts(o, names, &job);
  return job;
}

SlurmJob WriteSlurmRenderShardsJob(const SlurmJobOptions& o, int renders) {
  POVSCAN_THROW_UNLESS(o.work == SlurmWork::kValidate || o.work == SlurmWork::kCalibrate,
                       "--job",
                       "only a sweep or a calibration is sharded by its renders");
  POVSCAN_THROW_UNLESS(
      o.throttle >= 0, "--throttle", "must be >= 0 (0: no limit), got ", o.throttle);
  POVSCAN_THROW_UNLESS(o.tasks >= 1, "--tasks", "must be >= 1, got ", o.tasks);
  SlurmJob job;
  job.frames = renders;
  POVSCAN_THROW_UNLESS(o.tasks <= renders,
                       "--tasks",
                       o.tasks,
                       " tasks for ",
                       renders,
                       " renders: a task renders at least one, so use at most ",
                       renders);
  job.tasks = o.tasks;
  WriteScripts(o, {}, &job);
  return job;
}

namespace {

// The ids of `ids` that are set, joined by `sep`.
std::string JoinIds(const std::vector<std::string>& ids, const std::string& sep) {
  std::string list;
  for (const auto& id : ids)
    if (!id.empty()) list += (list.empty() ? "" : sep) + id;
  return list;
}

// Cancels the jobs `ids` (scancel); false if scancel failed.
bool Cancel(const std::vector<std::string>& ids) {
  const std::string list = JoinIds(ids, " ");
  if (list.empty()) return true;
  int status = 0;
  Run("scancel " + list + " 2>&1", &status);
  return status == 0;
}

// Throws Interrupted for `sig`, once the jobs `ids` were cancelled (or not: `cancelled`).
[[noreturn]] void Stopped(int sig, const std::vector<std::string>& ids, bool cancelled) {
  const std::string list = JoinIds(ids, " and ");
  throw Interrupted(
      sig,
      Str("interrupted by ",
          sig == SIGINT ? "SIGINT" : "SIGTERM",
          list.empty() ? std::string("; nothing was submitted")
                       : Str(": cancelled job ",
                             list,
                             cancelled ? "" : " (scancel failed: scancel them by hand)"),
          "; the finished tasks' folders are kept"));
}

}  // namespace

SlurmRun SubmitSlurmJob(const SlurmJob& job) {
  const auto t0 = std::chrono::steady_clock::now();
  const StopSignals signals;
  SlurmRun r;
  int status = 0;
  const std::string submit = "sbatch --parsable " + ShellQuote(job.render_script.string());
  const std::string array_out = Run(submit, &status);
  if (const int sig = StopSignals::Received()) {
    const std::vector<std::string> ids = {array_out.substr(0, array_out.find_first_of(";\n"))};
    Stopped(sig, ids, Cancel(ids));
  }
  r.array_id = JobId(array_out, submit, status);
  std::cerr << "povscan: submitted the render array as job " << r.array_id
            << "; waiting for the merge (Ctrl-C cancels both)\n";
  const std::string merge = "sbatch --parsable --wait --dependency=afterok:" + r.array_id + " " +
                            ShellQuote(job.merge_script.string());
  // Cancelling the merge (and the array) makes the waiting sbatch return.
  bool cancelled = false;
  const std::string out = Run(merge, &status, [&](const std::string& so_far) {
    cancelled = Cancel({r.array_id, so_far.substr(0, so_far.find_first_of(";\n"))});
  });
  // sbatch --wait returns the merge's exit code, but 0 for a merge cancelled because a task
  // failed: the final states say what happened.
  r.merge_id = out.substr(0, out.find_first_of(";\n"));
  if (const int sig = StopSignals::Received()) Stopped(sig, {r.array_id, r.merge_id}, cancelled);
  CheckCompleted(r.array_id, "the render array", job.log_dir);
  POVSCAN_THROW_UNLESS(!r.merge_id.empty(), "--submit", "'", merge, "' failed (exit ", status, ")");
  CheckCompleted(r.merge_id, "the merge", job.log_dir);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace povscan::pipeline
