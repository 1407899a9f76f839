#pragma once
// The Encoder Latching Server (paper, section 2) over plain POSIX TCP sockets: accepts controller
// connections one after another, decodes each stream, writes every location to CSV as it arrives
// and reports a summary per session. One bad connection never stops the server.
//
// POSIX sockets rather than Asio: one blocking connection at a time is all the protocol needs, and
// it keeps the module free of a further dependency.

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>

#include "sync/stream_decoder.h"

namespace povscan::sync {

/// Server settings.
struct LatchServerParams {
  std::string address{"127.0.0.1"};  ///< Listen address; loopback by default.
  int port{0};                       ///< 0 = any free port (see LatchingServer::port()).
  std::filesystem::path out_csv;     ///< Session 1 writes this file, session n > 1 "stem.n.csv".
  ByteOrder order{ByteOrder::kBig};  ///< Wire byte order.
  double receive_timeout_s{30};      ///< A silent connection is closed after this long.
};

/// One connection's result.
struct SessionSummary {
  int session{0};             ///< 1, 2, ...
  std::string peer;           ///< "address:port" of the controller.
  std::filesystem::path csv;  ///< Where its locations went.
  StreamStats stats;          ///< Counters, gaps, FIN.
  std::string error;          ///< Socket error that ended the session, if any.
  /// Multi-line human-readable summary.
  std::string Report() const;
};

/// Writes the CSV header `index,timestamp_s,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg`.
std::string LatchCsvHeader();

/// A listening server. Construct, then ServeOne() per session (or Serve()).
class LatchingServer {
 public:
  /// Binds and listens; throws Error naming the address and port on failure.
  explicit LatchingServer(LatchServerParams params);
  ~LatchingServer();
  LatchingServer(const LatchingServer&) = delete;
  LatchingServer& operator=(const LatchingServer&) = delete;

  /// The bound port.
  int port() const { return port_; }
  /// Accepts one connection and serves it to FIN or disconnect.
  SessionSummary ServeOne();
  /// Serves sessions until Stop() (or after one if `once`), calling `on_session` after each.
  void Serve(bool once, const std::function<void(const SessionSummary&)>& on_session);
  /// Makes a blocked ServeOne()/Serve() return; safe from another thread.
  void Stop();

 private:
  LatchServerParams params_;
  int listen_fd_{-1};
  int port_{0};
  int sessions_{0};
  std::atomic<bool> stopping_{false};
};

}  // namespace povscan::sync
