#include "image_proc/extractor_plugin.h"

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "core/error.h"
#include "image_proc/extractor_host_protocol.h"

extern char** environ;

namespace povscan::image_proc {
namespace fs = std::filesystem;

namespace {

// A message from the host or a plug-in, on one line.
std::string OneLine(const char* text) {
  std::string s(text, strnlen(text, host::kMessageChars));
  std::replace_if(
      s.begin(), s.end(), [](char c) { return c == '\n' || c == '\r'; }, ' ');
  return s;
}

std::string Source(const fs::path& plugin) { return "plug-in " + plugin.string(); }

std::string OnImage(const std::string& image) { return image.empty() ? "" : " on image " + image; }

}  // namespace

fs::path ExtractorHostPath() {
  const char* env = std::getenv("POVSCAN_EXTRACTOR_HOST");
  return env && *env ? fs::path(env) : fs::path(POVSCAN_EXTRACTOR_HOST);
}

/// One host process: its pid, its end of the socket and the shared file with its mapping.
class ExtractorPlugin::Host {
 public:
  explicit Host(const fs::path& plugin) : plugin_(plugin) { Start(); }
  ~Host() { Stop(false); }
  Host(const Host&) = delete;
  Host& operator=(const Host&) = delete;

  // Runs one band through the plug-in; `reply` gets its answer. Throws Error on a dead or stuck
  // host (which is then stopped).
  void Run(const host::Request& request,
           double timeout_s,
           const std::string& image,
           host::Reply* reply);
  // The shared file mapped with at least `bytes` (grown when needed).
  char* Shm(size_t bytes);
  // False once the host process has ended (it is then reaped).
  bool Alive();

 private:
  void Start();
  void Hello();
  // Waits up to `timeout_s` for one message of `n` bytes; throws naming what died or hung.
  void Receive(void* msg, size_t n, double timeout_s, const std::string& what);
  // Why the host ended (after the socket closed): "crashed (signal 11, ...)" or "exited (...)".
  std::string Death();
  void Stop(bool kill_first);

  fs::path plugin_;
  pid_t pid_{-1};
  int sock_{-1}, shm_fd_{-1};
  char* shm_{nullptr};
  size_t mapped_{0};
};

void ExtractorPlugin::Host::Start() {
  int fds[2];
  POVSCAN_THROW_UNLESS(socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) == 0,
                       Source(plugin_),
                       "cannot create a socket for its host: ",
                       std::strerror(errno));
  sock_ = fds[0];
  shm_fd_ = memfd_create("povscan-extractor-band", MFD_CLOEXEC);
  if (shm_fd_ < 0) {
    close(fds[1]);
    throw Error(Source(plugin_), Str("cannot create shared memory: ", std::strerror(errno)));
  }
  // The host gets its ends as fds 3 and 4 (dup2 clears close-on-exec).
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 3);
  posix_spawn_file_actions_adddup2(&actions, shm_fd_, 4);
  const std::string exe = ExtractorHostPath().string(), lib = plugin_.string();
  char* argv[] = {const_cast<char*>(exe.c_str()),
                  const_cast<char*>("3"),
                  const_cast<char*>("4"),
                  const_cast<char*>(lib.c_str()),
                  nullptr};
  const int rc = posix_spawn(&pid_, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    pid_ = -1;
    throw Error(Source(plugin_),
                Str("cannot start the plug-in host ", exe, ": ", std::strerror(rc)));
  }
  Hello();
}

void ExtractorPlugin::Host::Hello() {
  host::Hello hello;
  Receive(&hello, sizeof(hello), 30, " while loading");
  const std::string why = OneLine(hello.message);
  switch (hello.status) {
    case host::kReady:
      return;
    case host::kLoadFailed:
      throw Error(Source(plugin_), "cannot load the library: " + why);
    case host::kNoEntry:
      throw Error(Source(plugin_),
                  Str("not a povscan extractor: it exports no ",
                      POVSCAN_EXTRACTOR_ENTRY,
                      " (image_proc/povscan_extractor_abi.h)"));
    case host::kNullDescriptor:
      throw Error(Source(plugin_),
                  Str(POVSCAN_EXTRACTOR_ENTRY, " returned no descriptor or no extract function"));
    case host::kWrongVersion:
      throw Error(Source(plugin_),
                  Str("built for extractor ABI version ",
                      hello.abi_version,
                      ", but povscan supports version ",
                      POVSCAN_EXTRACTOR_ABI_VERSION,
                      "; rebuild it against this povscan_extractor_abi.h"));
  }
  throw Error(Source(plugin_), Str("its host answered an unknown status ", hello.status));
}

void ExtractorPlugin::Host::Receive(void* msg,
                                    size_t n,
                                    double timeout_s,
                                    const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd p{sock_, POLLIN, 0};
    const int ready = left > 0 ? poll(&p, 1, static_cast<int>(std::min<long long>(left, 1000))) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0 && left > 0) continue;
    if (ready == 0) {
      Stop(true);
      throw Error(Source(plugin_),
                  Str("did not answer within ", timeout_s, " s", what, "; killed"));
    }
    const ssize_t got = recv(sock_, msg, n, 0);
    if (got == static_cast<ssize_t>(n)) return;
    if (got < 0 && errno == EINTR) continue;
    throw Error(Source(plugin_), Death() + what);
  }
}

std::string ExtractorPlugin::Host::Death() {
  // The socket closed: the host has ended or is ending. One that closed it and lives on is
  // killed after 2 s, so this never waits for ever.
  int status = 0;
  pid_t r = 0;
  for (int i = 0; i < 200 && r == 0; ++i) {
    r = waitpid(pid_, &status, WNOHANG);
    if (r < 0 && errno == EINTR) r = 0;
    if (r == 0) usleep(10000);
  }
  const bool lived_on = r == 0;
  if (lived_on) {
    kill(pid_, SIGKILL);
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  pid_ = -1;
  Stop(false);
  if (lived_on) return "closed its connection to povscan (killed)";
  if (r > 0 && WIFSIGNALED(status))
    return Str("crashed (signal ", WTERMSIG(status), ", ", strsignal(WTERMSIG(status)), ")");
  if (r > 0 && WIFEXITED(status)) return Str("exited (status ", WEXITSTATUS(status), ")");
  return "ended";
}

void ExtractorPlugin::Host::Stop(bool kill_first) {
  if (sock_ >= 0) close(sock_);  // the host sees the end of its input and exits
  sock_ = -1;
  if (pid_ > 0) {
    // A host exits when its socket closes; one that does not within 1 s (or a stuck one) is
    // killed, so stopping is bounded.
    for (int i = 0; i < 100 && !kill_first; ++i) {
      if (waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        break;
      }
      usleep(10000);
    }
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      while (waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
      }
    }
    pid_ = -1;
  }
  if (shm_) munmap(shm_, mapped_);
  shm_ = nullptr;
  if (shm_fd_ >= 0) close(shm_fd_);
  shm_fd_ = -1;
}

bool ExtractorPlugin::Host::Alive() {
  if (pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == pid_) pid_ = -1;
  return pid_ > 0;
}

char* ExtractorPlugin::Host::Shm(size_t bytes) {
  if (bytes <= mapped_) return shm_;
  POVSCAN_THROW_UNLESS(ftruncate(shm_fd_, static_cast<off_t>(bytes)) == 0,
                       Source(plugin_),
                       "cannot size shared memory to ",
                       bytes,
                       " bytes: ",
                       std::strerror(errno));
  if (shm_) munmap(shm_, mapped_);
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, shm_fd_, 0);
  POVSCAN_THROW_UNLESS(p != MAP_FAILED, Source(plugin_), "cannot map shared memory");
  shm_ = static_cast<char*>(p);
  mapped_ = bytes;
  return shm_;
}

void ExtractorPlugin::Host::Run(const host::Request& request,
                                double timeout_s,
                                const std::string& image,
                                host::Reply* reply) {
  host::Request r = request;
  r.shm_bytes = mapped_;
  if (send(sock_, &r, sizeof(r), MSG_NOSIGNAL) != static_cast<ssize_t>(sizeof(r)))
    throw Error(Source(plugin_), Death() + " before" + OnImage(image));
  Receive(reply, sizeof(*reply), timeout_s, OnImage(image));
}

namespace {

host::Request RequestFor(const cv::Mat& image, const ExtractorParams& p, int first, int last) {
  host::Request r;
  r.params = {p.min_peak,
              p.background,
              p.cog_threshold,
              p.edge_level,
              p.min_flank_ratio,
              p.steger_sigma_px,
              p.window_px,
              0};
  r.width = image.cols;
  r.height = image.rows;
  r.first_row = first;
  r.last_row = last;
  return r;
}

// Column u's result from the shared file into `s`; "" if it is sound, else what is wrong.
std::string TakeColumn(const cv::Mat& image,
                       const char* shm,
                       const host::ShmLayout& layout,
                       int u,
                       int first,
                       int last,
                       StripeSample* s) {
  const uint8_t valid = reinterpret_cast<const uint8_t*>(shm + layout.valid)[u];
  if (valid == 0) return "";
  if (valid != 1) return Str("returned valid flag ", int(valid), " at column ", u, " (not 0 or 1)");
  const double row = reinterpret_cast<const double*>(shm + layout.row)[u];
  const double conf = reinterpret_cast<const double*>(shm + layout.confidence)[u];
  if (!std::isfinite(row)) return Str("returned row ", row, " at column ", u, " (not finite)");
  if (row < first - 0.5 || row > last + 0.5)
    return Str("returned row ",
               row,
               " at column ",
               u,
               ", outside the band of rows [",
               first,
               ", ",
               last,
               "] it was given (the image has ",
               image.rows,
               " rows)");
  if (!(conf >= 0 && conf <= 1))
    return Str("returned confidence ", conf, " at column ", u, " (expected 0..1)");
  s->v = row;
  s->valid = true;
  s->quality = conf;
  const int r = std::clamp(static_cast<int>(std::lround(row)), first, last);
  s->peak = image.at<float>(r, u);
  return "";
}

}  // namespace

ExtractorPlugin::ExtractorPlugin(fs::path path) : path_(std::move(path)) {
  Release(std::make_unique<Host>(path_));  // the first host checks that the library is usable
}

ExtractorPlugin::~ExtractorPlugin() = default;

std::unique_ptr<ExtractorPlugin::Host> ExtractorPlugin::Acquire() const {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    while (!idle_.empty()) {
      auto h = std::move(idle_.back());
      idle_.pop_back();
      if (h->Alive()) return h;  // a host that ended while idle is replaced
    }
  }
  return std::make_unique<Host>(path_);
}

void ExtractorPlugin::Release(std::unique_ptr<Host> host) const {
  std::lock_guard<std::mutex> lock(mutex_);
  idle_.push_back(std::move(host));
}

StripeProfile ExtractorPlugin::Extract(const cv::Mat& image,
                                       const ExtractorParams& params,
                                       int first_row,
                                       int last_row,
                                       const std::string& image_name) const {
  POVSCAN_THROW_UNLESS(image.type() == CV_32FC1, Source(path_), "expected a CV_32FC1 image");
  first_row = std::max(0, first_row);
  last_row = last_row < 0 ? image.rows - 1 : std::min(last_row, image.rows - 1);
  StripeProfile profile(image.cols);
  if (last_row < first_row) return profile;
  const host::ShmLayout layout(image.cols, last_row - first_row + 1);
  std::unique_ptr<Host> h = Acquire();
  char* shm = h->Shm(layout.bytes);
  for (int r = first_row; r <= last_row; ++r)
    std::memcpy(shm + layout.pixels + size_t(r - first_row) * image.cols * sizeof(float),
                image.ptr<float>(r),
                image.cols * sizeof(float));
  host::Reply reply;
  h->Run(RequestFor(image, params, first_row, last_row),
         params.plugin_timeout_s,
         image_name,
         &reply);  // a dead or stuck host throws and is dropped
  std::string wrong =
      reply.status != 0
          ? Str("failed (extract returned ", reply.status, "): ", OneLine(reply.message))
          : "";
  for (int u = 0; u < image.cols && wrong.empty(); ++u)
    wrong = TakeColumn(image, shm, layout, u, first_row, last_row, &profile[u]);
  Release(std::move(h));
  POVSCAN_THROW_UNLESS(wrong.empty(), Source(path_), wrong, OnImage(image_name));
  return profile;
}

const ExtractorPlugin& LoadPlugin(const fs::path& path) {
  static std::mutex mutex;
  static std::map<fs::path, std::unique_ptr<ExtractorPlugin>> loaded;
  static std::map<fs::path, Error> failed;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(path); it != loaded.end()) return *it->second;
  if (auto it = failed.find(path); it != failed.end()) throw it->second;
  try {
    return *loaded.emplace(path, std::make_unique<ExtractorPlugin>(path)).first->second;
  } catch (const Error& e) {
    failed.emplace(path, e);
    throw;
  }
}

}  // namespace povscan::image_proc
