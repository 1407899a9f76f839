// The live server over real sockets on 127.0.0.1: files outside the scan folder are refused in
// every spelling, the event stream pushes changes, a page that stops reading never blocks the
// writer, and the display buffer stays bounded.

#include "live/live_server.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <thread>

#include "core/error.h"

namespace povscan::live {
namespace {

namespace fs = std::filesystem;

int Connect(int port, int rcvbuf = 0) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf > 0) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof(rcvbuf));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
  return fd;
}

void Send(int fd, const std::string& target) {
  const std::string req =
      "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ASSERT_EQ(send(fd, req.data(), req.size(), 0), static_cast<ssize_t>(req.size()));
}

// The whole answer to one raw request (the target sent exactly as given, no normalisation).
std::string Get(int port, const std::string& target) {
  const int fd = Connect(port);
  Send(fd, target);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof(buf), 0)) > 0;) out.append(buf, n);
  close(fd);
  return out;
}

int Status(const std::string& answer) {
  return answer.size() > 12 ? std::stoi(answer.substr(9, 3)) : -1;
}

class LiveServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("povscan_live_server_" + std::to_string(getpid()));
    fs::remove_all(base_);
    fs::create_directories(base_ / "scan" / "images");
    std::ofstream(base_ / "scan" / "inside.txt") << "inside";
    std::ofstream(base_ / "secret.txt") << "SECRET";
    fs::create_symlink(base_ / "secret.txt", base_ / "scan" / "link.txt");
    root_ = base_ / "scan";
  }
  void TearDown() override { fs::remove_all(base_); }
  fs::path base_, root_;
};

TEST_F(LiveServerTest, ResolveInFolderRefusesEverythingOutside) {
  EXPECT_EQ(ResolveInFolder(root_, "inside.txt"), fs::canonical(root_ / "inside.txt"));
  EXPECT_TRUE(ResolveInFolder(root_, "images/../inside.txt") == std::nullopt);
  for (const char* bad : {"",
                          "..",
                          "../secret.txt",
                          "images/../../secret.txt",
                          "/etc/passwd",
                          "//etc/passwd",
                          "%2e%2e/secret.txt",
                          "..%2fsecret.txt",
                          "a\\..\\b",
                          "link.txt"})
    EXPECT_EQ(ResolveInFolder(root_, bad), std::nullopt) << bad;
  EXPECT_EQ(ResolveInFolder(root_, std::string("inside.txt\0x", 12)), std::nullopt);
}

TEST_F(LiveServerTest, FilesOutsideTheScanFolderAreRefusedOverHttp) {
  LiveState state;
  LiveServer server(&state, root_, {"127.0.0.1", 0});
  const int port = server.port();
  const std::string ok = Get(port, "/files/inside.txt");
  EXPECT_EQ(Status(ok), 200) << ok;
  EXPECT_NE(ok.find("inside"), std::string::npos);
  // Every way of spelling a way out: dot segments, absolute paths, percent-encoded (once or
  // twice), encoded slashes, a symbolic link. None may answer with the secret.
  for (const char* target : {"/files/../secret.txt",
                             "/files/images/../../secret.txt",
                             "/files//etc/passwd",
                             "/files/%2e%2e/secret.txt",
                             "/files/%2E%2E%2Fsecret.txt",
                             "/files/..%2fsecret.txt",
                             "/files/%252e%252e/secret.txt",
                             "/files/%2fetc%2fpasswd",
                             "/files/link.txt",
                             "/files/..%5csecret.txt",
                             "/../secret.txt",
                             "/%2e%2e/secret.txt"}) {
    const std::string answer = Get(port, target);
    EXPECT_TRUE(Status(answer) == 403 || Status(answer) == 404 || Status(answer) == 400)
        << target << ": " << answer.substr(0, 40);
    EXPECT_EQ(answer.find("SECRET"), std::string::npos) << target;
    EXPECT_EQ(answer.find("root:"), std::string::npos) << target;
  }
  EXPECT_EQ(Status(Get(port, "/files/../secret.txt")), 403);
  EXPECT_EQ(Status(Get(port, "/files/%2e%2e/secret.txt")), 403);
  EXPECT_EQ(Status(Get(port, "/files/nothing.txt")), 404);
  EXPECT_EQ(Status(Get(port, "/")), 200);
  EXPECT_EQ(Status(Get(port, "/three.min.js")), 200);
}

TEST_F(LiveServerTest, EventsPushEveryChange) {
  LiveState state;
  state.SetInfo({{"mode", "live"}});
  LiveServer server(&state, root_, {"127.0.0.1", 0});
  const int fd = Connect(server.port());
  Send(fd, "/api/events");
  auto read_until = [&](const std::string& what) {
    std::string got;
    char buf[4096];
    for (int i = 0; i < 200 && got.find(what) == std::string::npos; ++i) {
      const ssize_t n = recv(fd, buf, sizeof(buf), 0);
      if (n <= 0) break;
      got.append(buf, n);
    }
    return got;
  };
  const std::string first = read_until("event: state");
  EXPECT_NE(first.find("text/event-stream"), std::string::npos);
  EXPECT_NE(first.find("event: state"), std::string::npos);
  state.AddNote("a note that must reach the page");
  EXPECT_NE(read_until("a note that must reach the page").find("a note that must reach the page"),
            std::string::npos);
  close(fd);
}

TEST_F(LiveServerTest, APageThatStopsReadingNeverBlocksTheScan) {
  LiveState state;
  std::vector<web::PointRecord> batch(20000);
  state.AddPoints(batch, -1);
  LiveServer server(&state, root_, {"127.0.0.1", 0});
  // Pages that ask for points and events and then read nothing: their answers fill the sockets
  // and the server's threads block in send().
  std::vector<int> stalled;
  for (int i = 0; i < 4; ++i) {
    stalled.push_back(Connect(server.port(), 4096));
    Send(stalled.back(), i % 2 ? "/api/events" : "/api/points?from=0");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // The scan's side goes on: it never waits on a page (a lock held across a send would hang here).
  for (int i = 0; i < 2000; ++i) {
    state.AddPoints(std::vector<web::PointRecord>(100), -1);
    state.SetImagesDone(i);
  }
  EXPECT_EQ(state.StateJson()["points"], 20000u + 200000u);
  for (int fd : stalled) close(fd);
}

TEST(LiveState, DisplayPointsStayBoundedAndUniform) {
  LiveState state(1000);
  std::vector<web::PointRecord> points(10000);
  for (int i = 0; i < 10000; ++i) points[i].x = static_cast<float>(i);
  state.AddPoints(points, -1);
  size_t total = 0;
  uint64_t generation = 0;
  auto shown = state.Points(0, 100000, &total, &generation);
  EXPECT_LE(total, 1000u);
  EXPECT_GT(total, 500u);
  EXPECT_GT(generation, 0u);  // compacted: a page holding older indices starts again
  const nlohmann::json s = state.StateJson();
  EXPECT_EQ(s["points"], 10000u);  // the scan's count is not decimated
  const size_t stride = s["display"]["stride"];
  EXPECT_EQ(stride, 16u);
  for (size_t i = 0; i < shown.size(); ++i) EXPECT_FLOAT_EQ(shown[i].x, float(i * stride));
  // A page asking with a stale generation is answered from the start.
  uint64_t stale = generation - 1;
  EXPECT_EQ(state.Points(500, 10, &total, &stale).front().x, 0.f);
  EXPECT_EQ(stale, generation);
}

TEST(LiveState, KeepsOnlyTheNewestProfilePerCamera) {
  LiveState state;
  state.AddImages(std::vector<ImageRef>(6));
  for (int id = 0; id < 6; ++id) {
    web::ImageProfile p;
    p.image = id;
    p.camera = id % 2;
    state.SetLatest(p);
  }
  EXPECT_FALSE(state.Profile(0).has_value());
  EXPECT_FALSE(state.Profile(3).has_value());
  EXPECT_EQ(state.Latest(0)->image, 4);
  EXPECT_EQ(state.Latest(1)->image, 5);
}

TEST(LiveServer, ABusyPortIsOneClearError) {
  LiveState state;
  LiveServer first(&state, fs::temp_directory_path(), {"127.0.0.1", 0});
  try {
    LiveServer second(&state, fs::temp_directory_path(), {"127.0.0.1", first.port()});
    FAIL() << "bound twice";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(std::to_string(first.port())), std::string::npos);
  }
}

}  // namespace
}  // namespace povscan::live
