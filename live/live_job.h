#pragma once
// The entry points behind `povscan scan ... --live` and `povscan view DIR`: a LiveState, its
// observer on the scan and the server, put together; the CLI only turns flags into LiveOptions.

#include <filesystem>
#include <iosfwd>

#include "live/folder_view.h"
#include "live/live_server.h"
#include "pipeline/jobs.h"

namespace povscan::live {

/// How the live view is served.
struct LiveOptions {
  ServerOptions server;                  ///< Address and port (127.0.0.1:8765 by default).
  double linger_s{-1};                   ///< After the scan: serve this long; < 0 until Ctrl-C.
  size_t max_display_points{2'000'000};  ///< Points the page gets at most (decimated beyond).
};

/// Serves the live view on `live.server`, prints its address to `log`, runs pipeline::Scan with
/// the live observer added to `options`, prints the scan's brief report to `out`, then keeps
/// serving the finished scan for `live.linger_s` seconds or until SIGINT/SIGTERM. Throws Error
/// if the server cannot bind (before anything is scanned) or the scan fails.
pipeline::ScanOutcome LiveScan(const pipeline::SceneConfig& config,
                               const std::filesystem::path& dir,
                               pipeline::ScanOptions options,
                               const LiveOptions& live,
                               std::ostream& out,
                               std::ostream& log);

/// `povscan view DIR`: loads the finished scan folder, prints the address to `log` and serves it
/// for `live.linger_s` seconds or until SIGINT/SIGTERM.
FolderSummary ServeFolder(const std::filesystem::path& dir,
                          const LiveOptions& live,
                          std::ostream& log);

}  // namespace povscan::live
