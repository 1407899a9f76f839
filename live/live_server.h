#pragma once
// The live view's HTTP server (cpp-httplib from Debian): the page and three.js (web/, embedded),
// the state pushed as Server-Sent Events, and the data the page pulls at its own pace:
//
//   GET /                      the page (web/page/viewer.html) and its scripts
//   GET /api/info              the probe's figures, the mode (live | view), the title
//   GET /api/events            Server-Sent Events: `state` (LiveState::StateJson) on change
//   GET /api/state             the same once
//   GET /api/path              every frame's laser origin and pass
//   GET /api/points?from=N     display points from N: 24-byte records (web::PointRecord), at most
//                              65 536 per answer; headers X-Points-Total, X-Points-Generation
//   GET /api/latest?camera=C   the newest profile of camera C (a running scan)
//   GET /api/profile?image=I   image I's profile (a finished scan)
//   GET /api/image?image=I     image I as an 8-bit PNG of its rendered rows
//   GET /api/frame?index=F     frame F: pose, joints, images, points
//   GET /api/coverage.png      the coverage map; GET /api/report: report.json
//   GET /files/PATH            a file of the scan folder; anything outside it is refused
//
// It binds to 127.0.0.1 unless told otherwise. Its handlers run on their own threads and only
// read the LiveState, so the scan never waits for them.

#include <atomic>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "live/live_state.h"

namespace httplib {
class Server;
}

namespace povscan::live {

/// Where the server listens.
struct ServerOptions {
  std::string address{"127.0.0.1"};  ///< Only this machine by default.
  int port{8765};                    ///< 0: any free port.
  int max_event_streams{16};         ///< Pages at once (each holds one connection open).
};

/// The default port of `--live` and `povscan view`.
constexpr int kDefaultPort = 8765;

/// The file under `root` that URL path `relative` (as decoded by the HTTP library) names, or
/// nullopt if it is empty, absolute, holds a ".." component, a backslash, a NUL or a '%' (a
/// second level of percent-encoding), or resolves (through symbolic links too) outside `root`.
std::optional<std::filesystem::path> ResolveInFolder(const std::filesystem::path& root,
                                                     const std::string& relative);

/// Serves `state` and the files of `root` until destroyed or Stop().
class LiveServer {
 public:
  /// Binds and starts serving. Throws Error naming the address and port if it cannot bind.
  LiveServer(LiveState* state, std::filesystem::path root, const ServerOptions& options);
  /// Stops serving.
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;
  /// The port it listens on.
  int port() const { return port_; }
  /// http://ADDRESS:PORT/
  std::string url() const;
  /// Pages connected to the event stream now.
  int streams() const { return streams_; }
  /// Stops serving (idempotent); open event streams end within a second.
  void Stop();

 private:
  void Route();        // all of the below
  void RoutePage();    // the page and its scripts
  void RouteScan();    // info, state, path, points
  void RouteImages();  // profiles and images
  void RouteFiles();   // frames, coverage, report, the folder's files
  void RouteEvents();  // the Server-Sent Events stream

  LiveState* state_;
  std::filesystem::path root_;
  ServerOptions options_;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  int port_{0};
  std::atomic<int> streams_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace povscan::live
