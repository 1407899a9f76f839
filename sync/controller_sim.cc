#include "sync/controller_sim.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <random>
#include <thread>

#include "core/error.h"
#include "sync/spsc_ring.h"

namespace povscan::sync {

const EnumNames<LatchMode>& LatchModeNames() {
  static const EnumNames<LatchMode> names = {
      {"interrupt", LatchMode::kInterrupt}, {"react", LatchMode::kReact}, {"sig", LatchMode::kSig}};
  return names;
}

std::string LatchModeName(LatchMode m) { return NameOf(LatchModeNames(), m); }

LatchMode ParseLatchMode(const std::string& name, const std::string& source) {
  LatchMode m{};
  if (!ParseName(LatchModeNames(), name, &m))
    throw Error(source,
                Str("unknown latching mode '", name, "'; expected ", ListNames(LatchModeNames())));
  return m;
}

ControllerParams LoadControllerParams(const YamlNode& node) {
  ControllerParams p;
  YamlMap m(node);
  if (auto n = m.Maybe("mode")) p.mode = ParseLatchMode(n->AsString(), n->Source());
  m.Get("cycle_ms", &p.cycle_ms, Positive());
  m.Get("interrupt_max_delay_ms", &p.interrupt_max_delay_ms, NonNegative());
  m.Get("timer_resolution_ms", &p.timer_resolution_ms, NonNegative());
  m.Get("pulse_ms", &p.pulse_ms, Positive());
  m.Get("time_scale", &p.time_scale, NonNegative());
  int cap = static_cast<int>(p.ring_capacity);
  m.Get("ring_capacity", &cap, Between(1, 1 << 24));
  p.ring_capacity = static_cast<size_t>(cap);
  if (auto n = m.Maybe("byte_order")) p.order = ParseByteOrder(n->AsString(), n->Source());
  m.Get("padded_fin", &p.padded_fin);
  m.Finish();
  return p;
}

std::vector<Latch> ComputeLatches(const std::function<RigidTransform(double)>& pose_at,
                                  const std::vector<double>& triggers,
                                  const ControllerParams& p) {
  std::vector<Latch> out;
  if (triggers.empty()) return out;
  std::mt19937_64 rng(p.seed);
  const double res = p.timer_resolution_ms * 1e-3;
  auto stamp = [&](double t) { return res > 0 ? std::floor(t / res + 1e-9) * res : t; };
  auto latch = [&](double t) { out.push_back({t, stamp(t), pose_at(t)}); };
  if (p.mode == LatchMode::kInterrupt) {
    std::uniform_real_distribution<double> delay(0, p.interrupt_max_delay_ms * 1e-3);
    for (double t : triggers) latch(t + delay(rng));
    return out;
  }
  // Major-cycle checks at phase + k * cycle; the phase is unknown to the probe.
  const double cycle = p.cycle_ms * 1e-3, pulse = p.pulse_ms * 1e-3;
  const double phase = std::uniform_real_distribution<double>(0, cycle)(rng);
  size_t next = 0;  // first trigger not yet seen by a check
  bool was_high = false;
  for (double c = triggers.front() - cycle + phase; next < triggers.size() || was_high;
       c += cycle) {
    if (p.mode == LatchMode::kReact) {
      // A rising edge since the last check, however short the pulse.
      bool edge = false;
      while (next < triggers.size() && triggers[next] <= c) {
        edge = true;
        ++next;
      }
      if (edge) latch(c);
      was_high = false;
    } else {
      // SIG sees only the level at the check instant.
      while (next < triggers.size() && triggers[next] + pulse <= c) ++next;
      const bool high = next < triggers.size() && triggers[next] <= c && c < triggers[next] + pulse;
      if (high && !was_high) latch(c);
      was_high = high;
      if (high) ++next;
    }
  }
  return out;
}

namespace {

int Connect(const std::string& host, int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  POVSCAN_THROW_UNLESS(fd >= 0, "controller", "socket: ", std::strerror(errno));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    close(fd);
    throw Error("--host", Str("not an IPv4 address: '", host, "'"));
  }
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    const std::string err = std::strerror(errno);
    close(fd);
    throw Error(Str(host, ":", port), Str("cannot connect to the latching server: ", err));
  }
  return fd;
}

void SendAll(int fd, const uint8_t* data, size_t n) {
  while (n > 0) {
    const ssize_t k = send(fd, data, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    POVSCAN_THROW_UNLESS(k > 0, "controller", "send: ", std::strerror(errno));
    data += k;
    n -= static_cast<size_t>(k);
  }
}

}  // namespace

ControllerStats RunController(const std::function<RigidTransform(double)>& pose_at,
                              const std::vector<double>& triggers,
                              const ControllerParams& p,
                              const std::string& host,
                              int port) {
  const std::vector<Latch> latches = ComputeLatches(pose_at, triggers, p);
  ControllerStats stats;
  stats.triggers = triggers.size();
  stats.latched = latches.size();
  const int fd = Connect(host, port);
  SpscRing<LocPacket> ring(p.ring_capacity);
  std::atomic<bool> producer_done{false};
  const auto start = std::chrono::steady_clock::now();
  const double t0 = latches.empty() ? 0 : latches.front().true_time_s;

  // Producer: save_locations(), latching in (scaled) real time.
  std::thread producer([&] {
    for (size_t i = 0; i < latches.size(); ++i) {
      if (p.time_scale > 0) {
        std::this_thread::sleep_until(
            start + std::chrono::duration<double>((latches[i].true_time_s - t0) / p.time_scale));
      }
      LocPacket pkt;
      pkt.index = static_cast<uint16_t>(i & 0xFFFF);
      pkt.timestamp_s = latches[i].timestamp_s;
      pkt.location = ToVPlus(latches[i].X);
      if (p.time_scale > 0) {
        ring.TryPush(pkt);  // a full ring drops this location; counted in ring.overflows()
      } else {
        while (!ring.TryPush(pkt)) std::this_thread::yield();  // unpaced: wait, never drop
      }
    }
    producer_done = true;
  });

  // Consumer: the lower-priority sender task.
  std::exception_ptr error;
  try {
    std::vector<uint8_t> batch;
    for (;;) {
      const bool done = producer_done.load();  // read before draining: nothing can follow
      batch.clear();
      while (batch.size() < 64 * kPacketSize) {
        auto pkt = ring.TryPop();
        if (!pkt) break;
        const auto bytes = EncodeLoc(*pkt, p.order);
        batch.insert(batch.end(), bytes.begin(), bytes.end());
        ++stats.sent;
      }
      if (!batch.empty()) {
        SendAll(fd, batch.data(), batch.size());
        continue;
      }
      if (done) break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (p.padded_fin) {
      const auto fin = EncodeFinPadded();
      SendAll(fd, fin.data(), fin.size());
    } else {
      SendAll(fd, reinterpret_cast<const uint8_t*>("FIN"), 3);
    }
  } catch (...) {
    error = std::current_exception();
  }
  producer.join();
  close(fd);
  if (error) std::rethrow_exception(error);
  stats.overflows = ring.overflows();
  return stats;
}

}  // namespace povscan::sync
