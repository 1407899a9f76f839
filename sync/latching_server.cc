#include "sync/latching_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace povscan::sync {

std::string LatchCsvHeader() {
  return "index,timestamp_s,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg";
}

std::string SessionSummary::Report() const {
  std::ostringstream os;
  os << "session " << session << " from " << peer << ": " << stats.packets << " packets, "
     << stats.gaps.size() << " gaps, " << stats.duplicates << " duplicates, " << stats.bytes_skipped
     << " bytes skipped, " << stats.truncated << " truncated, " << stats.non_finite
     << " non-finite, FIN " << (stats.fin ? "received" : "NOT received") << "; wrote "
     << csv.string();
  if (!error.empty()) os << "\n  ended by: " << error;
  if (!stats.gaps.empty()) {
    os << "\n  gaps:";
    size_t shown = 0;
    for (const auto& [a, b] : stats.gaps) {
      if (++shown > 20) {
        os << " ... (" << stats.gaps.size() - 20 << " more)";
        break;
      }
      os << " [" << a << "-" << b << "]";
    }
  }
  return os.str();
}

LatchingServer::LatchingServer(LatchServerParams params) : params_(std::move(params)) {
  const std::string where = Str(params_.address, ":", params_.port);
  listen_fd_ = socket(AF_INET, SOCK_STREAM, 0);
  POVSCAN_THROW_UNLESS(listen_fd_ >= 0, where, "socket: ", std::strerror(errno));
  const int one = 1;
  setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(params_.port));
  if (inet_pton(AF_INET, params_.address.c_str(), &addr.sin_addr) != 1) {
    close(listen_fd_);
    throw Error("--address", Str("not an IPv4 address: '", params_.address, "'"));
  }
  if (bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      listen(listen_fd_, 64) != 0) {
    const std::string err = std::strerror(errno);
    close(listen_fd_);
    throw Error(where, Str("cannot listen: ", err));
  }
  socklen_t len = sizeof(addr);
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

LatchingServer::~LatchingServer() {
  if (listen_fd_ >= 0) close(listen_fd_);
}

void LatchingServer::Stop() {
  stopping_ = true;
  if (listen_fd_ >= 0) shutdown(listen_fd_, SHUT_RDWR);
}

SessionSummary LatchingServer::ServeOne() {
  SessionSummary s;
  s.session = ++sessions_;
  s.csv = s.session == 1 ? params_.out_csv
                         : params_.out_csv.parent_path() /
                               Str(params_.out_csv.stem().string(), ".", s.session, ".csv");
  sockaddr_in peer{};
  socklen_t len = sizeof(peer);
  int fd = -1;
  while (fd < 0) {
    fd = accept(listen_fd_, reinterpret_cast<sockaddr*>(&peer), &len);
    if (fd < 0 && errno != EINTR) {
      s.error = stopping_ ? "server stopped" : Str("accept: ", std::strerror(errno));
      --sessions_;
      s.session = 0;
      return s;
    }
  }
  char ip[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &peer.sin_addr, ip, sizeof(ip));
  s.peer = Str(ip, ":", ntohs(peer.sin_port));

  std::ofstream csv(s.csv);
  POVSCAN_THROW_UNLESS(csv.good(), s.csv.string(), "cannot write CSV file");
  csv << LatchCsvHeader() << "\n";
  csv.precision(17);
  StreamDecoder decoder(params_.order);
  auto write = [&](const DecodedLocation& d) {
    const auto& l = d.packet.location;
    csv << d.sequence << ',' << d.packet.timestamp_s << ',' << l.x << ',' << l.y << ',' << l.z
        << ',' << l.yaw << ',' << l.pitch << ',' << l.roll << '\n';
  };
  std::vector<uint8_t> buf(64 * 1024);
  while (!decoder.stats().fin) {
    pollfd pfd{fd, POLLIN, 0};
    const int ready = poll(&pfd, 1, static_cast<int>(params_.receive_timeout_s * 1000));
    if (ready == 0) {
      s.error = Str("no data for ", params_.receive_timeout_s, " s");
      break;
    }
    if (ready < 0) {
      if (errno == EINTR) continue;
      s.error = Str("poll: ", std::strerror(errno));
      break;
    }
    const ssize_t n = recv(fd, buf.data(), buf.size(), 0);
    if (n == 0) break;  // the controller closed the connection
    if (n < 0) {
      if (errno == EINTR) continue;
      s.error = Str("recv: ", std::strerror(errno));
      break;
    }
    decoder.Feed(std::span<const uint8_t>(buf.data(), static_cast<size_t>(n)), write);
    csv.flush();  // nothing received is lost if the connection drops next
  }
  decoder.Finish();
  close(fd);
  s.stats = decoder.stats();
  return s;
}

void LatchingServer::Serve(bool once,
                           const std::function<void(const SessionSummary&)>& on_session) {
  while (!stopping_) {
    SessionSummary s = ServeOne();
    if (s.session == 0 || (stopping_ && s.peer.empty())) break;
    if (on_session) on_session(s);
    if (once) break;
  }
}

}  // namespace povscan::sync
