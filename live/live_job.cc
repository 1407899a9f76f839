#include "live/live_job.h"

#include <atomic>
#include <csignal>
#include <ostream>
#include <thread>

#include "core/error.h"
#include "live/live_observer.h"
#include "pipeline/html_report.h"

namespace povscan::live {
namespace fs = std::filesystem;

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnSignal(int) { g_interrupted = true; }

// Serves until `seconds` have passed (< 0: forever) or SIGINT/SIGTERM arrives.
void Linger(double seconds) {
  g_interrupted = false;
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  const auto t0 = std::chrono::steady_clock::now();
  while (!g_interrupted &&
         (seconds < 0 ||
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
}

std::string Until(const LiveOptions& live) {
  return live.linger_s < 0 ? "until Ctrl-C" : Str("for ", live.linger_s, " s");
}

void Announce(const LiveServer& server, const LiveOptions& live, std::ostream& log) {
  log << "live view: " << server.url() << "\n";
  if (live.server.address != "127.0.0.1" && live.server.address != "localhost")
    log << "live view: listening on " << live.server.address
        << ": anyone who can reach this machine can see the scan\n";
  log.flush();
}

}  // namespace

pipeline::ScanOutcome LiveScan(const pipeline::SceneConfig& config,
                               const fs::path& dir,
                               pipeline::ScanOptions options,
                               const LiveOptions& live,
                               std::ostream& out,
                               std::ostream& log) {
  fs::create_directories(dir);
  LiveState state(live.max_display_points);
  nlohmann::json info = pipeline::ViewerInfo(config);
  info["mode"] = "live";
  info["title"] = config.file.stem().string();
  info["dir"] = fs::absolute(dir).string();
  state.SetInfo(info);
  LiveServer server(&state, dir, live.server);
  Announce(server, live, log);
  LiveObserver observer(&state, config.coverage.sample_step_mm);
  options.observers.push_back(&observer);
  pipeline::ScanOutcome outcome;
  try {
    outcome = pipeline::Scan(config, dir, options);
  } catch (const Error& e) {
    state.AddNote(Str("the scan failed: ", e.what()));
    state.SetStatus("failed");
    throw;
  }
  std::error_code ec;
  if (outcome.adaptive && fs::exists(dir / "coverage.png", ec))
    state.SetCoverageFile(dir / "coverage.png", outcome.adaptive->coverage.Fraction());
  state.SetReportFile(dir / "report.json");
  state.SetStatus("done");
  out << outcome.BriefReport(dir);
  out.flush();
  if (live.linger_s != 0) {
    log << "live view: the finished scan stays at " << server.url() << " " << Until(live) << "\n";
    log.flush();
    Linger(live.linger_s);
  }
  return outcome;
}

FolderSummary ServeFolder(const fs::path& dir, const LiveOptions& live, std::ostream& log) {
  LiveState state(live.max_display_points);
  const FolderSummary s = LoadFolder(dir, &state);
  LiveServer server(&state, dir, live.server);
  Announce(server, live, log);
  log << "view: " << s.frames << " frames, " << s.images << " images, " << s.points
      << " points; serving " << Until(live) << "\n";
  log.flush();
  Linger(live.linger_s);
  return s;
}

}  // namespace povscan::live
