#include "scene_gen/povray_runner.h"

#include <sys/resource.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/stop_signals.h"
#include "image_proc/image_file.h"
#include "scene_gen/povray_process_internal.h"

namespace povscan::scene_gen {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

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
  m.Get("frames_per_process", &p.frames_per_process, Between(0, 10000));
  m.Get("timeout_s", &p.timeout_s, Between(0.1, 1e6));
  m.Get("row_band", &p.row_band);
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

// Bytes free for an unprivileged writer on the file system holding `p`.
double FreeBytes(fs::path p) {
  while (!p.empty() && !fs::exists(p) && p != p.parent_path()) p = p.parent_path();
  struct statvfs s {};
  if (statvfs(p.empty() ? "." : p.c_str(), &s) != 0) return -1;
  return static_cast<double>(s.f_bavail) * static_cast<double>(s.f_frsize);
}

// " (no space left on the device: N bytes free)" when the disk holding `p` is (nearly) full.
std::string DiskFullNote(const fs::path& p) {
  const double free = FreeBytes(p);
  if (free < 0 || free > 4 << 20) return "";
  return Str(": no space left on the device (", static_cast<long long>(free), " bytes free)");
}

void WriteFileAtomically(const fs::path& p, const std::string& text) {
  const fs::path tmp =
      p.parent_path() / (".tmp-" + p.filename().string() + "-" + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    POVSCAN_THROW_UNLESS(out.good(), p.string(), "cannot write file", DiskFullNote(p));
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw Error(p.string(), Str("cannot write file", DiskFullNote(p)));
    }
  }
  fs::rename(tmp, p);
}

std::string PovrayBinary(const RenderParams& params) {
  if (const char* env = std::getenv("POVSCAN_POVRAY"); env && *env) return env;
  return params.povray;
}

// povray's options except the input, output, library paths and rows: the render settings.
std::vector<std::string> SettingArgs(const RenderJob& job, const RenderParams& p) {
  if (job.display) {
    std::vector<std::string> a = {"+W" + std::to_string(job.width),
                                  "+H" + std::to_string(job.height),
                                  "+FN8",
                                  "-D",
                                  "-P",
                                  "+A0.1",
                                  "+AM2",
                                  "+R2"};
    if (p.threads > 0) a.push_back("+WT" + std::to_string(p.threads));
    return a;
  }
  const int k = p.supersample;
  const int pad = job.mesh_camera ? 1 : 0;  // the mesh camera's extra top row
  std::vector<std::string> a = {"+W" + std::to_string(k * job.width),
                                "+H" + std::to_string(k * job.height + pad),
                                "+FN16",
                                "Grayscale_Output=on",
                                "File_Gamma=1.0",
                                "-D",
                                "-P"};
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

int LastRow(const RenderJob& j) { return j.last_row < 0 ? j.height - 1 : j.last_row; }

// +SR/+ER for rows [first, last] (0-based) of the job's sensor, below a mesh camera's padding row;
// none for display pictures.
std::vector<std::string> RowArgs(const RenderJob& j, const RenderParams& p, int first, int last) {
  if (j.display) return {};
  const int k = p.supersample, pad = j.mesh_camera ? 1 : 0;
  return {"+SR" + std::to_string(k * first + 1 + pad),
          "+ER" + std::to_string(k * (last + 1) + pad)};
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

std::string SettingsLine(const RenderJob& j, const RenderParams& p) {
  std::vector<std::string> a = SettingArgs(j, p);
  for (auto& r : RowArgs(j, p, j.first_row, LastRow(j))) a.push_back(r);
  return Join(a);
}

// "f000003_cam1.pov" -> a POV-Ray string literal.
std::string PovString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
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

std::string PovrayVersion(const RenderParams& params) {
  static std::mutex mutex;
  static std::map<std::string, std::string> known;
  const std::string program = PovrayBinary(params);
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = known.find(program); it != known.end()) return it->second;
  const std::string path = internal::ResolveProgram(program);
  POVSCAN_THROW_UNLESS(
      !path.empty(),
      "render",
      "cannot start '",
      program,
      "': no such executable (is POV-Ray installed? scripts/setup.sh installs it)");
  const fs::path log = fs::temp_directory_path() / Str("povscan-povray-version-", getpid(), ".txt");
  const pid_t pid = internal::SpawnInOwnGroup({path, "--version"}, log);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string version;
  {
    std::ifstream in(log);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("POV-Ray ", 0) == 0) {
        version = line;
        break;
      }
  }
  std::error_code ec;
  fs::remove(log, ec);
  POVSCAN_THROW_UNLESS(!version.empty(),
                       "render",
                       "'",
                       program,
                       " --version' printed no 'POV-Ray <version>' line: is it POV-Ray?");
  known[program] = version;
  return version;
}

std::string Provenance(const RenderJob& job, const RenderParams& p) {
  const std::string lines = "povray: " + PovrayVersion(p) + "\ntemplates: " + TemplatesKey() +
                            "\nsettings: " + SettingsLine(job, p) + "\n";
  return HashText(job.scene_text + '\n' + job.dependency_key + '\n' + lines) + "\n" + lines;
}

std::string CacheKey(const RenderJob& job, const RenderParams& p) {
  const std::string prov = Provenance(job, p);
  return prov.substr(0, prov.find('\n'));
}

namespace {

// povray gives up when its worker thread does not start in time, which happens on a loaded
// machine; such a render is simply tried again.
constexpr const char* kTransientFailure = "Timed out waiting for worker thread startup";
constexpr int kMaxAttempts = 2;           // an image is retried once
constexpr int kMaxTransientAttempts = 4;  // and up to three times after a transient failure
constexpr auto kPollInterval = std::chrono::milliseconds(10);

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

// The sums of the "(N seconds)" figures on povray's statistics lines starting with `label`, and
// of the "N CPU-seconds" on the line after each.
std::array<double, 2> SumStatistic(const std::string& log, const std::string& label) {
  std::array<double, 2> sum{0, 0};
  std::istringstream in(log);
  bool after = false;
  for (std::string l; std::getline(in, l);) {
    if (after) {
      if (const size_t cpu = l.find(" CPU-seconds"); cpu != std::string::npos) {
        const size_t start = l.rfind(' ', cpu - 1);
        sum[1] += std::atof(l.c_str() + (start == std::string::npos ? 0 : start + 1));
      }
      after = false;
    }
    const size_t at = l.find(label);
    const size_t open = l.rfind('(');
    if (at == std::string::npos || open == std::string::npos || open < at) continue;
    sum[0] += std::atof(l.c_str() + open + 1);
    after = true;
  }
  return sum;
}

// A PNG file ends with an empty IEND chunk; a file cut short does not.
bool EndsWithPngTrailer(const fs::path& p) {
  static const char kIend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', '\xae', '\x42', '\x60', '\x82'};
  std::ifstream in(p, std::ios::binary | std::ios::ate);
  if (!in || in.tellg() < 60) return false;
  char tail[12];
  in.seekg(-12, std::ios::end);
  return in.read(tail, 12) && std::equal(tail, tail + 12, kIend);
}

// Removes a folder when it goes out of scope, also while an exception unwinds.
struct RemoveOnExit {
  explicit RemoveOnExit(fs::path d) : dir(std::move(d)) {}
  RemoveOnExit(const RemoveOnExit&) = delete;
  RemoveOnExit& operator=(const RemoveOnExit&) = delete;
  ~RemoveOnExit() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path dir;
};

// The process id in a temporary's name: ".tmp-batch-PID-N" or ".tmp-NAME-PID"; -1 if none.
pid_t TemporaryOwner(const std::string& name) {
  std::smatch m;
  static const std::regex batch(R"(^\.tmp-batch-([0-9]+)-[0-9]+$)"), file(R"(^\.tmp-.*-([0-9]+)$)");
  if (std::regex_match(name, m, batch) || std::regex_match(name, m, file)) {
    const long pid = std::strtol(m[1].str().c_str(), nullptr, 10);
    return pid > 0 && pid < (1L << 30) ? static_cast<pid_t>(pid) : -1;
  }
  return -1;
}

// Removes the temporaries in `dir` that a process no longer running left behind (povscan killed by
// SIGKILL, or a machine that lost power), so that a resumed render leaves the folder clean.
void RemoveDeadTemporaries(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const pid_t owner = TemporaryOwner(e.path().filename().string());
    if (owner > 0 && owner != getpid() && kill(owner, 0) != 0 && errno == ESRCH)
      fs::remove_all(e.path(), ec);
  }
}

// One povray process rendering `jobs` as frames 1..n of an animation.
struct Batch {
  std::vector<size_t> jobs;
  int first_row{0}, last_row{0};
  fs::path dir;  // private temporary folder: driver, log, povray's output
  pid_t pid{-1};
  size_t taken{0};  // frames moved into place so far
  Clock::time_point start, last_progress;
  fs::path Frame(size_t k, const char* ext) const {  // povray's name for frame k (0-based)
    if (jobs.size() == 1) return dir / (std::string("f") + ext);
    const int digits = static_cast<int>(std::to_string(jobs.size()).size());
    char name[32];
    std::snprintf(name, sizeof(name), "f%0*zu%s", digits, k + 1, ext);
    return dir / name;
  }
};

// Why a frame of a batch failed.
struct Failure {
  size_t job;
  std::string reason;
  bool transient{false};
};

class Renderer {
 public:
  Renderer(const std::vector<RenderJob>& jobs,
           const RenderParams& params,
           const ProgressFn& progress,
           const ImageReadyFn& on_image)
      : jobs_(jobs), p_(params), progress_(progress), on_image_(on_image) {
    attempts_.assign(jobs.size(), 0);
    provenance_.resize(jobs.size());
  }
  ~Renderer() { StopAll(false); }  // unwinding: no callbacks, the finished frames are redone

  RenderStats Run();

 private:
  std::vector<size_t> Prepare();
  void Plan(const std::vector<size_t>& todo);
  void Launch(std::vector<size_t> jobs);
  void Poll(Batch& b);
  bool Take(Batch& b, size_t k);
  void Finish(Batch& b, int status, bool timed_out);
  void Fail(const Failure& f);
  void StopAll(bool keep_finished = true);
  void Done(size_t job);

  const std::vector<RenderJob>& jobs_;
  const RenderParams& p_;
  const ProgressFn& progress_;
  const ImageReadyFn& on_image_;
  std::string program_;
  std::vector<int> attempts_;
  std::vector<std::string> provenance_;
  std::deque<std::vector<size_t>> queue_;
  std::map<pid_t, Batch> running_;
  RenderStats stats_;
  int done_{0}, serial_{0};
};

std::vector<size_t> Renderer::Prepare() {
  std::vector<size_t> todo;
  std::set<fs::path> swept;
  for (size_t i = 0; i < jobs_.size(); ++i) {
    const RenderJob& j = jobs_[i];
    for (const fs::path& dir : {j.scene_file.parent_path(), j.image_file.parent_path()})
      if (swept.insert(dir).second) {
        fs::create_directories(dir);
        RemoveDeadTemporaries(dir);
      }
    if (!fs::exists(j.scene_file) || ReadFile(j.scene_file) != j.scene_text)
      WriteFileAtomically(j.scene_file, j.scene_text);
    provenance_[i] = Provenance(j, p_);
    const fs::path key_file = j.image_file.string() + ".key";
    if (fs::exists(j.image_file) && fs::exists(key_file) && ReadFile(key_file) == provenance_[i]) {
      ++stats_.reused;
      continue;
    }
    fs::remove(key_file);  // the image about to be replaced no longer matches any key
    todo.push_back(i);
  }
  return todo;
}

// Batches: jobs rendered with the same settings and folder, ordered by their rows so that a batch's
// union of rows stays close to each job's own, split evenly over the processes.
void Renderer::Plan(const std::vector<size_t>& todo) {
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i : todo)
    groups[Join(SettingArgs(jobs_[i], p_)) + '|' + jobs_[i].scene_file.parent_path().string()]
        .push_back(i);
  const int procs = p_.processes > 0 ? p_.processes : DefaultProcesses();
  for (auto& [key, group] : groups) {
    std::stable_sort(group.begin(), group.end(), [&](size_t a, size_t b) {
      return std::make_pair(jobs_[a].first_row, LastRow(jobs_[a])) <
             std::make_pair(jobs_[b].first_row, LastRow(jobs_[b]));
    });
    const size_t n = group.size();
    size_t per = p_.frames_per_process > 0
                     ? static_cast<size_t>(p_.frames_per_process)
                     : std::clamp<size_t>((n + procs - 1) / procs, 1, kMaxFramesPerProcess);
    for (size_t s = 0; s < n; s += per)
      queue_.emplace_back(group.begin() + s, group.begin() + std::min(n, s + per));
  }
}

void Renderer::Launch(std::vector<size_t> jobs) {
  Batch b;
  b.jobs = std::move(jobs);
  const RenderJob& j0 = jobs_[b.jobs[0]];
  b.first_row = j0.first_row;
  b.last_row = LastRow(j0);
  std::ostringstream driver;
  driver << "#version 3.7;\n// povscan: frame k of this animation is scene k of the list.\n"
         << "#declare Povscan_Frame_Scenes = array[" << b.jobs.size() << "] {\n";
  for (size_t k = 0; k < b.jobs.size(); ++k) {
    const RenderJob& j = jobs_[b.jobs[k]];
    b.first_row = std::min(b.first_row, j.first_row);
    b.last_row = std::max(b.last_row, LastRow(j));
    driver << "  " << PovString(fs::absolute(j.scene_file).string())
           << (k + 1 < b.jobs.size() ? ",\n" : "\n");
  }
  driver << "}\n#include Povscan_Frame_Scenes[max(frame_number, 1) - 1]\n";
  b.dir = j0.image_file.parent_path() / Str(".tmp-batch-", getpid(), "-", serial_++);
  fs::remove_all(b.dir);
  try {
    fs::create_directories(b.dir);
    WriteFileAtomically(b.dir / "driver.pov", driver.str());
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove_all(b.dir, ec);
    const std::string disk = DiskFullNote(b.dir);
    if (disk.empty()) throw;
    StopAll();
    throw Error(j0.image_file.string(), Str("cannot write the image", disk));
  }

  std::vector<std::string> args = {program_,
                                   "+I" + (b.dir / "driver.pov").string(),
                                   "+O" + (b.dir / "f.png").string(),
                                   "-V",
                                   "+L" + TemplateDir().string(),
                                   "+L" + j0.scene_file.parent_path().string()};
  for (auto& a : SettingArgs(j0, p_)) args.push_back(a);
  for (auto& a : RowArgs(j0, p_, b.first_row, b.last_row)) args.push_back(a);
  if (b.jobs.size() > 1) {
    args.push_back("+KFI1");
    args.push_back("+KFF" + std::to_string(b.jobs.size()));
  }
  for (size_t ji : b.jobs) ++attempts_[ji];
  b.start = b.last_progress = Clock::now();
  b.pid = internal::SpawnInOwnGroup(args, b.dir / "log.txt");
  ++stats_.processes;
  running_.emplace(b.pid, std::move(b));
}

// Moves frame k of `b` into place if povray's image decodes with the expected size and type.
bool Renderer::Take(Batch& b, size_t k) {
  const size_t ji = b.jobs[k];
  const RenderJob& j = jobs_[ji];
  const fs::path tmp = b.Frame(k, ".png");
  const int s = j.display ? 1 : p_.supersample;
  if (!EndsWithPngTrailer(tmp)) return false;  // missing or cut short (decoding it would warn)
  cv::Mat img = image_proc::ReadImageFile(tmp);
  const int pad = (j.mesh_camera && !j.display) ? 1 : 0;
  if (img.empty() || img.cols != s * j.width || img.rows != s * j.height + pad ||
      img.type() != (j.display ? CV_8UC3 : CV_16UC1))
    return false;
  bool changed = false;
  if (pad) {  // the mesh camera's padding row on top
    img = img.rowRange(pad, img.rows).clone();
    changed = true;
  }
  // The batch rendered the union of its jobs' rows: rows outside this job's own are blacked out
  // (they are black already where the rows bound the light, the window of interest or the band).
  if (!j.display) {
    const int first = s * j.first_row, end = s * (LastRow(j) + 1);
    for (const cv::Range r :
         {cv::Range(s * b.first_row, first), cv::Range(end, s * (b.last_row + 1))})
      if (r.end > r.start && cv::countNonZero(img.rowRange(r)) > 0) {
        img.rowRange(r).setTo(0);
        changed = true;
        ++stats_.masked;
      }
  }
  if (s > 1) {
    // Box-average k x k sub-samples: their mean position is the pixel centre, so no shift.
    cv::Mat f, lo;
    img.convertTo(f, CV_32F);
    cv::resize(f, lo, cv::Size(j.width, j.height), 0, 0, cv::INTER_AREA);
    lo.convertTo(img, CV_16U);
    changed = true;
  }
  if (changed) try {
      image_proc::WriteImageFile(tmp, img);
    } catch (const Error&) {
      throw Error(j.image_file.string(), Str("cannot write image", DiskFullNote(b.dir)));
    }
  fs::rename(tmp, j.image_file);
  WriteFileAtomically(j.image_file.string() + ".key", provenance_[ji]);
  ++stats_.rendered;
  b.last_progress = Clock::now();
  Done(ji);
  return true;
}

void Renderer::Done(size_t job) {
  ++done_;
  if (progress_) progress_(done_, static_cast<int>(jobs_.size()));
  if (on_image_) on_image_(job, false);
}

// Takes the frames povray has finished: frame k is complete once frame k + 1 has begun.
void Renderer::Poll(Batch& b) {
  int status = 0;
  rusage ru{};
  const pid_t r = wait4(b.pid, &status, WNOHANG, &ru);
  if (r == b.pid) {
    stats_.child_cpu_s += ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                          1e-6 * ru.ru_stime.tv_usec;
    Finish(b, status, false);
    return;
  }
  while (b.taken + 1 < b.jobs.size() && (fs::exists(b.Frame(b.taken + 1, ".png")) ||
                                         fs::exists(b.Frame(b.taken + 1, ".pov-state")))) {
    if (!Take(b, b.taken)) break;  // povray goes on; Finish names the broken frame
    ++b.taken;
  }
  if (std::chrono::duration<double>(Clock::now() - b.last_progress).count() > p_.timeout_s) {
    kill(-b.pid, SIGKILL);
    while (wait4(b.pid, &status, 0, &ru) < 0 && errno == EINTR) {
    }
    stats_.child_cpu_s += ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec + ru.ru_stime.tv_sec +
                          1e-6 * ru.ru_stime.tv_usec;
    Finish(b, status, true);
  }
}

// povray has exited (or was killed after a time-out): takes every frame it finished, then retries
// the first one it did not and queues the rest.
void Renderer::Finish(Batch& b, int status, bool timed_out) {
  Batch batch = std::move(b);
  running_.erase(batch.pid);
  // No longer in running_, so StopAll would not see it: its folder goes however this ends (a full
  // disk or a failing callback can throw out of Take).
  const RemoveOnExit remove_dir{batch.dir};
  stats_.child_wall_s += std::chrono::duration<double>(Clock::now() - batch.start).count();
  const fs::path log_file = batch.dir / "log.txt";
  const std::string log = fs::exists(log_file) ? ReadFile(log_file) : "";
  const auto parse = SumStatistic(log, "Parse Time:"), trace = SumStatistic(log, "Trace Time:");
  stats_.povray_parse_s += parse[0];
  stats_.povray_trace_s += trace[0];
  stats_.povray_parse_cpu_s += parse[1];
  stats_.povray_trace_cpu_s += trace[1];
  while (batch.taken < batch.jobs.size() && Take(batch, batch.taken)) ++batch.taken;
  if (batch.taken == batch.jobs.size()) return;
  const size_t failed = batch.jobs[batch.taken];
  const bool exited_ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  Failure f{failed, "", log.find(kTransientFailure) != std::string::npos};
  if (timed_out)
    f.reason =
        Str("povray wrote no image for ", p_.timeout_s, " s (render.timeout_s) and was killed");
  else if (exited_ok)
    f.reason = "povray exited but its image is missing or broken (not a " +
               std::to_string(jobs_[failed].width) + "x" + std::to_string(jobs_[failed].height) +
               " PNG)";
  else
    f.reason =
        Str("povray failed (",
            WIFEXITED(status) ? Str("exit code ", WEXITSTATUS(status))
                              : Str("signal ", WTERMSIG(status), ", ", strsignal(WTERMSIG(status))),
            "); its output ends:",
            Tail(log, 12));
  for (size_t k = batch.taken + 1; k < batch.jobs.size(); ++k) --attempts_[batch.jobs[k]];
  // The failed image alone first, so that its retry says what is wrong with it; then the rest.
  if (batch.taken + 1 < batch.jobs.size())
    queue_.emplace_front(batch.jobs.begin() + batch.taken + 1, batch.jobs.end());
  Fail(f);
}

void Renderer::Fail(const Failure& f) {
  const RenderJob& j = jobs_[f.job];
  const int limit = f.transient ? kMaxTransientAttempts : kMaxAttempts;
  if (attempts_[f.job] < limit) {
    ++stats_.retried;
    queue_.push_front({f.job});
    return;
  }
  StopAll();
  const std::string disk = DiskFullNote(j.image_file.parent_path());
  if (!disk.empty())
    throw Error(j.image_file.string(),
                Str("cannot write the image", disk, " (scene ", j.scene_file.string(), ")"));
  throw Error(j.scene_file.string(),
              Str(f.reason,
                  "\n  (tried ",
                  attempts_[f.job],
                  " times; the ",
                  stats_.rendered,
                  " images rendered so far are kept: rerun to resume)"));
}

// Stops every povray process, keeping the frames each finished if `keep_finished`.
void Renderer::StopAll(bool keep_finished) {
  for (auto& [pid, b] : running_) {
    internal::KillAndReap(pid);
    try {
      while (keep_finished && b.taken < b.jobs.size() && Take(b, b.taken)) ++b.taken;
    } catch (const std::exception&) {  // a full disk, a failing callback: the frame is redone
    }
    std::error_code ec;
    fs::remove_all(b.dir, ec);
  }
  running_.clear();
}

RenderStats Renderer::Run() {
  const auto t0 = Clock::now();
  program_ = internal::ResolveProgram(PovrayBinary(p_));
  const std::vector<size_t> todo = Prepare();
  done_ = stats_.reused;
  if (progress_) progress_(done_, static_cast<int>(jobs_.size()));
  if (on_image_)
    for (size_t i = 0, t = 0; i < jobs_.size(); ++i) {
      if (t < todo.size() && todo[t] == i) {
        ++t;
        continue;
      }
      on_image_(i, true);
    }
  Plan(todo);
  const int max_procs = p_.processes > 0 ? p_.processes : DefaultProcesses();
  StopSignals signals;
  while (!queue_.empty() || !running_.empty()) {
    if (const int sig = StopSignals::Received()) {
      StopAll();
      throw Interrupted(sig,
                        Str("interrupted by ",
                            sig == SIGINT ? "SIGINT" : "SIGTERM",
                            " after ",
                            stats_.rendered + stats_.reused,
                            " of ",
                            jobs_.size(),
                            " images; those are kept: rerun the same command to resume"));
    }
    while (!queue_.empty() && static_cast<int>(running_.size()) < max_procs) {
      auto next = std::move(queue_.front());
      queue_.pop_front();
      Launch(std::move(next));
    }
    std::this_thread::sleep_for(kPollInterval);
    std::vector<pid_t> pids;
    for (const auto& [pid, b] : running_) pids.push_back(pid);
    for (pid_t pid : pids)
      if (auto it = running_.find(pid); it != running_.end()) Poll(it->second);
  }
  // A signal during the last poll is honoured too: the caller asked to stop.
  if (const int sig = StopSignals::Received())
    throw Interrupted(sig,
                      Str("interrupted by ",
                          sig == SIGINT ? "SIGINT" : "SIGTERM",
                          " after all ",
                          jobs_.size(),
                          " images; rerun the same command to go on"));
  stats_.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return stats_;
}

}  // namespace

RenderStats RenderAll(const std::vector<RenderJob>& jobs,
                      const RenderParams& params,
                      const ProgressFn& progress,
                      const ImageReadyFn& on_image) {
  if (jobs.empty()) return {};
  Renderer r(jobs, params, progress, on_image);
  return r.Run();
}

}  // namespace povscan::scene_gen
