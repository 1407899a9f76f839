// The latching server over real sockets on 127.0.0.1.

#include "sync/latching_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <future>
#include <random>

#include "sync/pose_interpolation.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::sync {
namespace {

namespace fs = std::filesystem;

// A raw TCP client for the tests.
class Client {
 public:
  explicit Client(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;  // send each write at once (no Nagle delay waiting for an ACK)
    setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    EXPECT_EQ(connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  }
  ~Client() { Close(); }
  void Send(const std::vector<uint8_t>& b) {
    size_t off = 0;
    while (off < b.size()) {
      const ssize_t k = send(fd_, b.data() + off, b.size() - off, MSG_NOSIGNAL);
      ASSERT_GT(k, 0);
      off += static_cast<size_t>(k);
    }
  }
  void Close() {
    if (fd_ >= 0) close(fd_);
    fd_ = -1;
  }

 private:
  int fd_{-1};
};

std::vector<uint8_t> Packets(int first, int n) {
  std::vector<uint8_t> s;
  for (int i = first; i < first + n; ++i) {
    LocPacket p;
    p.index = static_cast<uint16_t>(i & 0xFFFF);
    p.timestamp_s = 0.005 * i;
    p.location = {0.1 * i, -1, 200, 0, 180, 0};
    const auto b = EncodeLoc(p);
    s.insert(s.end(), b.begin(), b.end());
  }
  return s;
}

std::vector<uint8_t> Fin() {
  const auto f = EncodeFinPadded();
  return {f.begin(), f.end()};
}

struct Fixture {
  fs::path dir;
  std::unique_ptr<LatchingServer> server;
  explicit Fixture(const std::string& name) : dir(test::TempDir(name)) {
    LatchServerParams p;
    p.out_csv = dir / "latched.csv";
    p.receive_timeout_s = 10;
    server = std::make_unique<LatchingServer>(p);
  }
};

TEST(LatchingServerTest, TenThousandsOfPacketsAcrossTheWrapNothingLost) {
  Fixture f("wrap");
  auto session = std::async(std::launch::async, [&] { return f.server->ServeOne(); });
  {
    Client c(f.server->port());
    // 70,000 packets: the 16-bit index wraps at 65,536. Sent in odd-sized chunks.
    const auto all = Packets(0, 70000);
    for (size_t off = 0; off < all.size(); off += 4093)
      c.Send(
          std::vector<uint8_t>(all.begin() + off, all.begin() + std::min(all.size(), off + 4093)));
    c.Send(Fin());
  }
  const SessionSummary s = session.get();
  EXPECT_EQ(s.stats.packets, 70000u);
  EXPECT_TRUE(s.stats.gaps.empty());
  EXPECT_TRUE(s.stats.fin);
  const auto rows = ReadLatchCsv(s.csv);
  ASSERT_EQ(rows.size(), 70000u);
  EXPECT_EQ(rows.back().sequence, 69999u);
  EXPECT_NEAR(rows[66000].X.translation().x(), 6600, 1e-9);
}

TEST(LatchingServerTest, GarbageDuplicateAndGap) {
  Fixture f("garbage");
  auto session = std::async(std::launch::async, [&] { return f.server->ServeOne(); });
  {
    Client c(f.server->port());
    c.Send(Packets(0, 3));
    c.Send({0xDE, 0xAD, 0xBE, 0xEF});
    c.Send(Packets(2, 1));  // duplicate of index 2
    c.Send(Packets(6, 2));  // gap 3-5
    c.Send(Fin());
    c.Send(Packets(8, 5));  // after FIN: ignored
  }
  const SessionSummary s = session.get();
  EXPECT_EQ(s.stats.packets, 5u);
  EXPECT_EQ(s.stats.duplicates, 1u);
  EXPECT_EQ(s.stats.bytes_skipped, 4u);
  ASSERT_EQ(s.stats.gaps.size(), 1u);
  EXPECT_EQ(s.stats.gaps[0], (std::pair<uint64_t, uint64_t>{3, 5}));
  EXPECT_NE(s.Report().find("[3-5]"), std::string::npos) << s.Report();
  EXPECT_EQ(ReadLatchCsv(s.csv).size(), 5u);
}

TEST(LatchingServerTest, TruncatedPacketAndDisconnectBeforeFin) {
  Fixture f("truncated");
  auto session = std::async(std::launch::async, [&] { return f.server->ServeOne(); });
  {
    Client c(f.server->port());
    auto b = Packets(0, 4);
    b.resize(3 * 61 + 20);
    c.Send(b);
  }  // disconnects
  const SessionSummary s = session.get();
  EXPECT_EQ(s.stats.packets, 3u);
  EXPECT_EQ(s.stats.truncated, 1u);
  EXPECT_FALSE(s.stats.fin);
  EXPECT_NE(s.Report().find("FIN NOT received"), std::string::npos);
  EXPECT_EQ(ReadLatchCsv(s.csv).size(), 3u);  // everything received was written
}

TEST(LatchingServerTest, TwoSessionsInARowAndABadOneBetween) {
  Fixture f("two");
  std::vector<SessionSummary> sessions;
  std::thread t([&] {
    for (int i = 0; i < 3; ++i) sessions.push_back(f.server->ServeOne());
  });
  {
    Client c(f.server->port());
    c.Send(Packets(0, 10));
    c.Send(Fin());
  }
  {
    Client bad(f.server->port());
    bad.Send({1, 2, 3, 4, 5, 6, 7, 8, 9});  // nonsense, then gone
  }
  {
    Client c(f.server->port());
    c.Send(Packets(0, 20));
    c.Send(Fin());
  }
  t.join();
  ASSERT_EQ(sessions.size(), 3u);
  EXPECT_EQ(sessions[0].stats.packets, 10u);
  EXPECT_EQ(sessions[1].stats.packets, 0u);
  EXPECT_EQ(sessions[1].stats.bytes_skipped, 9u);
  EXPECT_EQ(sessions[2].stats.packets, 20u);
  EXPECT_EQ(sessions[0].csv, f.dir / "latched.csv");
  EXPECT_EQ(sessions[2].csv, f.dir / "latched.3.csv");
  EXPECT_EQ(ReadLatchCsv(sessions[2].csv).size(), 20u);
}

TEST(LatchingServerTest, StreamSplitAtEveryByteOffset) {
  // Three packets and FIN, sent as two writes split at every offset, one session per offset.
  Fixture f("split");
  auto stream = Packets(0, 3);
  const auto fin = Fin();
  stream.insert(stream.end(), fin.begin(), fin.end());
  std::vector<SessionSummary> sessions;
  for (size_t k = 0; k <= stream.size(); ++k) {
    auto session = std::async(std::launch::async, [&] { return f.server->ServeOne(); });
    {
      Client c(f.server->port());
      c.Send(std::vector<uint8_t>(stream.begin(), stream.begin() + k));
      c.Send(std::vector<uint8_t>(stream.begin() + k, stream.end()));
    }
    sessions.push_back(session.get());
  }
  ASSERT_EQ(sessions.size(), stream.size() + 1);
  for (size_t k = 0; k < sessions.size(); ++k) {
    EXPECT_EQ(sessions[k].stats.packets, 3u) << "split at " << k;
    EXPECT_TRUE(sessions[k].stats.fin) << "split at " << k;
    EXPECT_EQ(sessions[k].stats.bytes_skipped, 0u) << "split at " << k;
  }
}

TEST(LatchingServerTest, StopUnblocksAccept) {
  Fixture f("stop");
  auto session = std::async(std::launch::async, [&] { return f.server->ServeOne(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  f.server->Stop();
  EXPECT_EQ(session.get().session, 0);
}

}  // namespace
}  // namespace povscan::sync
