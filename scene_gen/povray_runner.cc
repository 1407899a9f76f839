#include "scene_gen/povray_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "core/error.h"

extern char** environ;

namespace povscan::scene_gen {
namespace fs = std::filesystem;

RenderParams LoadRenderParams(const YamlNode& node) {
  RenderParams p;
  YamlMap m(node);
  m.Get("processes", &p.processes, Between(0, 256));
  m.Get("supersample", &p.supersample, Between(1, 8));
  m.GetChoice("antialias", &p.antialias, {"none", "am1", "am2"});
  m.Get("aa_threshold", &p.aa_threshold, Between(0, 3));
  m.Get("aa_depth", &p.aa_depth, Between(1, 9));
  m.Get("povray", &p.povray);
  m.Get("threads", &p.threads, Between(0, 256));
  m.Finish();
  return p;
}

std::string HashText(const std::string& text) {
  uint64_t a = 1469598103934665603ull, b = 0x84222325cbf29ce4ull;
  for (unsigned char c : text) {
    a = (a ^ c) * 1099511628211ull;
    b = (b ^ c) * 0x100000001b3ull;
    b ^= b >> 29;
  }
  char buf[33];
  std::snprintf(buf,
                sizeof(buf),
                "%016llx%016llx",
                static_cast<unsigned long long>(a),
                static_cast<unsigned long long>(b));
  return buf;
}

fs::path TemplateDir() {
  if (const char* env = std::getenv("POVSCAN_TEMPLATES"); env && *env) return env;
  return POVSCAN_TEMPLATE_DIR;
}

namespace {

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), p.string(), "cannot read file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteFileAtomically(const fs::path& p, const std::string& text) {
  const fs::path tmp =
      p.parent_path() / (".tmp-" + p.filename().string() + "-" + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    POVSCAN_THROW_UNLESS(out.good(), tmp.string(), "cannot write file");
    out << text;
  }
  fs::rename(tmp, p);
}

std::string PovrayBinary(const RenderParams& params) {
  if (const char* env = std::getenv("POVSCAN_POVRAY"); env && *env) return env;
  return params.povray;
}

std::vector<std::string> PovrayArgs(const RenderJob& job,
                                    const RenderParams& p,
                                    const fs::path& out) {
  if (job.display) {
    std::vector<std::string> a = {PovrayBinary(p),
                                  "+I" + job.scene_file.string(),
                                  "+O" + out.string(),
                                  "+W" + std::to_string(job.width),
                                  "+H" + std::to_string(job.height),
                                  "+FN8",
                                  "-D",
                                  "-V",
                                  "-P",
                                  "+A0.1",
                                  "+AM2",
                                  "+R2",
                                  "+L" + TemplateDir().string(),
                                  "+L" + job.scene_file.parent_path().string()};
    if (p.threads > 0) a.push_back("+WT" + std::to_string(p.threads));
    return a;
  }
  const int k = p.supersample;
  const int last = job.last_row < 0 ? job.height - 1 : job.last_row;
  const int pad = job.mesh_camera ? 1 : 0;  // the mesh camera's extra top row
  std::vector<std::string> a = {
      PovrayBinary(p),
      "+I" + job.scene_file.string(),
      "+O" + out.string(),
      "+W" + std::to_string(k * job.width),
      "+H" + std::to_string(k * job.height + pad),
      "+FN16",
      "Grayscale_Output=on",
      "File_Gamma=1.0",
      "-D",
      "-V",
      "-P",
      "+SR" + std::to_string(k * job.first_row + 1 + pad),
      "+ER" + std::to_string(k * (last + 1) + pad),
      "+L" + TemplateDir().string(),
      "+L" + job.scene_file.parent_path().string(),
  };
  if (p.threads > 0) a.push_back("+WT" + std::to_string(p.threads));
  if (p.antialias == "none") {
    a.push_back("-A");
  } else {
    char threshold[32];
    std::snprintf(threshold, sizeof(threshold), "+A%.4f", p.aa_threshold);
    a.push_back(threshold);
    a.push_back(p.antialias == "am1" ? "+AM1" : "+AM2");
    a.push_back("+R" + std::to_string(p.aa_depth));
    a.push_back("-J");
  }
  return a;
}

// povray gives up when its worker thread does not start in time, which happens on a loaded
// machine; such a render is simply tried again.
constexpr const char* kTransientFailure = "Timed out waiting for worker thread startup";
constexpr int kMaxAttempts = 3;

struct Running {
  size_t job;
  int attempt{1};
  fs::path tmp_image;
  fs::path log;
  std::chrono::steady_clock::time_point start;
};

std::string Tail(const std::string& text, size_t max_lines) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  std::string out;
  for (size_t i = lines.size() > max_lines ? lines.size() - max_lines : 0; i < lines.size(); ++i)
    out += "\n    " + lines[i];
  return out;
}

}  // namespace

int DefaultProcesses() {
  return kProcessesPerCore * std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

std::string TemplatesKey() {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(TemplateDir()))
    if (e.path().extension() == ".inc" || e.path().extension() == ".pov")
      files[e.path().filename().string()] = ReadFile(e.path());
  std::string all;
  for (const auto& [name, text] : files) all += name + '\n' + text + '\n';
  return HashText(all);
}

std::string CacheKey(const RenderJob& job, const RenderParams& p) {
  std::string args;
  for (const auto& a : PovrayArgs(job, p, "out")) args += a + ' ';
  return HashText(job.scene_text + '\n' + job.dependency_key + '\n' + args);
}

RenderStats RenderAll(const std::vector<RenderJob>& jobs,
                      const RenderParams& params,
                      const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  RenderStats stats;
  const int max_procs = params.processes > 0 ? params.processes : DefaultProcesses();
  // Decide what to render; write scene files.
  std::vector<size_t> todo;
  std::vector<std::string> keys(jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    const RenderJob& j = jobs[i];
    fs::create_directories(j.scene_file.parent_path());
    fs::create_directories(j.image_file.parent_path());
    if (!fs::exists(j.scene_file) || ReadFile(j.scene_file) != j.scene_text)
      WriteFileAtomically(j.scene_file, j.scene_text);
    keys[i] = CacheKey(j, params);
    const fs::path key_file = j.image_file.string() + ".key";
    if (fs::exists(j.image_file) && fs::exists(key_file) && ReadFile(key_file) == keys[i]) {
      ++stats.reused;
      continue;
    }
    fs::remove(key_file);  // the image about to be replaced no longer matches any key
    todo.push_back(i);
  }
  int done = stats.reused;
  if (progress) progress(done, static_cast<int>(jobs.size()));

  std::map<pid_t, Running> running;
  size_t next = 0;
  auto launch = [&](size_t ji, int attempt = 1) {
    const RenderJob& j = jobs[ji];
    Running r;
    r.job = ji;
    r.attempt = attempt;
    r.tmp_image = j.image_file.parent_path() / (".tmp-" + j.image_file.stem().string() + "-" +
                                                std::to_string(getpid()) + ".png");
    r.log = j.image_file.parent_path() / (".tmp-" + j.image_file.stem().string() + ".log");
    const auto args = PovrayArgs(j, params, r.tmp_image);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, r.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = 0;
    r.start = std::chrono::steady_clock::now();
    const int rc = posix_spawnp(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    POVSCAN_THROW_UNLESS(rc == 0,
                         "render",
                         "cannot start '",
                         argv[0],
                         "': ",
                         std::strerror(rc),
                         " (is POV-Ray installed? scripts/setup.sh installs it)");
    running.emplace(pid, std::move(r));
  };
  auto finish = [&](pid_t pid, int status, const rusage& ru) {
    Running r = std::move(running.at(pid));
    running.erase(pid);
    const RenderJob& j = jobs[r.job];
    stats.child_wall_s +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - r.start).count();
    stats.child_cpu_s += ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                         1e-6 * ru.ru_stime.tv_usec;
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(r.tmp_image);
    if (!ok) {
      const std::string log = fs::exists(r.log) ? ReadFile(r.log) : "";
      fs::remove(r.tmp_image);
      fs::remove(r.log);
      if (log.find(kTransientFailure) != std::string::npos && r.attempt < kMaxAttempts) {
        ++stats.retried;
        launch(r.job, r.attempt + 1);
        return;
      }
      throw Error(j.scene_file.string(),
                  Str("povray failed (",
                      WIFEXITED(status) ? Str("exit code ", WEXITSTATUS(status))
                                        : Str("signal ", WTERMSIG(status)),
                      "); its output ends:",
                      Tail(log, 12)));
    }
    fs::remove(r.log);
    if ((params.supersample > 1 || j.mesh_camera) && !j.display) {
      // Box-average k x k sub-samples: their mean position is the pixel centre, so no shift.
      cv::Mat hi = cv::imread(r.tmp_image.string(), cv::IMREAD_UNCHANGED);
      POVSCAN_THROW_UNLESS(!hi.empty(), r.tmp_image.string(), "cannot read povray's output");
      if (j.mesh_camera) hi = hi.rowRange(1, hi.rows).clone();  // the padding row
      cv::Mat f, lo;
      hi.convertTo(f, CV_32F);
      cv::resize(f, lo, cv::Size(j.width, j.height), 0, 0, cv::INTER_AREA);
      lo.convertTo(hi, CV_16U);
      POVSCAN_THROW_UNLESS(
          cv::imwrite(r.tmp_image.string(), hi), r.tmp_image.string(), "cannot write image");
    }
    fs::rename(r.tmp_image, j.image_file);
    WriteFileAtomically(j.image_file.string() + ".key", keys[r.job]);
    ++stats.rendered;
    ++done;
    if (progress) progress(done, static_cast<int>(jobs.size()));
  };
  try {
    while (next < todo.size() || !running.empty()) {
      while (next < todo.size() && static_cast<int>(running.size()) < max_procs)
        launch(todo[next++]);
      int status = 0;
      rusage ru{};
      const pid_t pid = wait4(-1, &status, 0, &ru);
      if (pid < 0) {
        if (errno == EINTR) continue;
        throw Error("render", Str("wait4 failed: ", std::strerror(errno)));
      }
      if (running.count(pid)) finish(pid, status, ru);
    }
  } catch (...) {
    for (auto& [pid, r] : running) {
      kill(pid, SIGTERM);
      waitpid(pid, nullptr, 0);
      fs::remove(r.tmp_image);
      fs::remove(r.log);
    }
    throw;
  }
  stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace povscan::scene_gen
