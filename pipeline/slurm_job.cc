#include "pipeline/slurm_job.h"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/error.h"
#include "pipeline/files.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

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

std::string RenderScript(const SlurmJobOptions& o, const fs::path& dir, const fs::path& logs) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by 'povscan slurm': task K of this array renders shard K/" << o.tasks << " of\n"
    << "# " << o.config.string() << " into " << (dir / "shards").string() << "/K.\n"
    << "#SBATCH --job-name=povscan-render\n"
    << "#SBATCH --array=0-" << o.tasks - 1 << (o.throttle > 0 ? Str("%", o.throttle) : "") << "\n"
    << "#SBATCH --output=" << (logs / "render-%A_%a.out").string() << "\n"
    << SbatchLines(o.sbatch) << "set -euo pipefail\n"
    << "K=${SLURM_ARRAY_TASK_ID:?run this script with sbatch: it is a job array}\n"
    << "exec " << ShellQuote(o.program.string()) << " render " << ShellQuote(o.config.string())
    << " -o " << ShellQuote((dir / "shards").string() + "/") << "\"$K\" --shard \"$K/" << o.tasks
    << "\" -q" << JoinQuoted(o.render_args) << "\n";
  return s.str();
}

std::string MergeScript(const SlurmJobOptions& o, const fs::path& dir, const fs::path& logs) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by 'povscan slurm': merges the " << o.tasks << " shards into " << dir.string()
    << "\n"
    << "# (submit it with --dependency=afterok:ARRAY_JOB_ID, as submit.sh does).\n"
    << "#SBATCH --job-name=povscan-merge\n"
    << "#SBATCH --output=" << (logs / "merge-%j.out").string() << "\n"
    << "#SBATCH --kill-on-invalid-dep=yes\n"
    << SbatchLines(o.sbatch) << "set -euo pipefail\n"
    << "exec " << ShellQuote(o.program.string()) << " reconstruct";
  for (int k = 0; k < o.tasks; ++k) s << " " << ShellQuote((dir / "shards" / Str(k)).string());
  s << " -o " << ShellQuote(dir.string()) << " -q" << JoinQuoted(o.merge_args) << "\n";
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
  WriteTextAtomically(file, text);
  fs::permissions(file,
                  fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
}

// Runs `command` through the shell; its stdout, and its exit status in *status.
std::string Run(const std::string& command, int* status) {
  FILE* pipe = popen(command.c_str(), "r");
  POVSCAN_THROW_UNLESS(pipe, "--submit", "cannot run '", command, "'");
  std::string out;
  char buf[4096];
  for (size_t n; (n = fread(buf, 1, sizeof(buf), pipe)) > 0;) out.append(buf, n);
  const int st = pclose(pipe);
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

SlurmJob WriteSlurmJob(const SceneConfig& c, const SlurmJobOptions& o) {
  POVSCAN_THROW_UNLESS(o.tasks >= 1, "--tasks", "must be >= 1, got ", o.tasks);
  POVSCAN_THROW_UNLESS(o.throttle >= 0, "--throttle", "must be >= 1, got ", o.throttle);
  const RayCaster truth(c.workpiece);
  const int frames = static_cast<int>(PlanFor(c, truth, std::nullopt, o.max_frames).frames.size());
  POVSCAN_THROW_UNLESS(o.tasks <= frames,
                       "--tasks",
                       o.tasks,
                       " tasks for a scan of ",
                       frames,
                       " frames: a task renders at least one frame, so use at most ",
                       frames);
  SlurmJobOptions abs = o;
  abs.config = fs::absolute(o.config);
  const fs::path dir = fs::absolute(o.dir);
  SlurmJob job;
  job.log_dir = dir / "slurm";
  fs::create_directories(job.log_dir);
  fs::create_directories(dir / "shards");
  job.render_script = job.log_dir / "render.sbatch";
  job.merge_script = job.log_dir / "merge.sbatch";
  job.submit_script = job.log_dir / "submit.sh";
  WriteScript(job.render_script, RenderScript(abs, dir, job.log_dir));
  WriteScript(job.merge_script, MergeScript(abs, dir, job.log_dir));
  WriteScript(job.submit_script, SubmitScript());
  job.tasks = o.tasks;
  job.frames = frames;
  return job;
}

SlurmRun SubmitSlurmJob(const SlurmJob& job) {
  const auto t0 = std::chrono::steady_clock::now();
  SlurmRun r;
  int status = 0;
  const std::string submit = "sbatch --parsable " + ShellQuote(job.render_script.string());
  r.array_id = JobId(Run(submit, &status), submit, status);
  std::cerr << "povscan: submitted the render array as job " << r.array_id
            << "; waiting for the merge (interrupting leaves the jobs queued: scancel "
            << r.array_id << ")\n";
  const std::string merge = "sbatch --parsable --wait --dependency=afterok:" + r.array_id + " " +
                            ShellQuote(job.merge_script.string());
  const std::string out = Run(merge, &status);
  // sbatch --wait returns the merge's exit code, but 0 for a merge cancelled because a task
  // failed: the final states say what happened.
  r.merge_id = out.substr(0, out.find_first_of(";\n"));
  CheckCompleted(r.array_id, "the render array", job.log_dir);
  POVSCAN_THROW_UNLESS(!r.merge_id.empty(), "--submit", "'", merge, "' failed (exit ", status, ")");
  CheckCompleted(r.merge_id, "the merge", job.log_dir);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace povscan::pipeline
