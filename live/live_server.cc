#include "live/live_server.h"

#include <httplib.h>

#include <charconv>
#include <fstream>

#include "core/error.h"
#include "web/assets.h"

namespace povscan::live {
namespace fs = std::filesystem;
using httplib::Request;
using httplib::Response;

namespace {

constexpr size_t kMaxPointsPerAnswer = 65536;
constexpr auto kEventPeriod = std::chrono::milliseconds(100);  // at most 10 states a second
constexpr auto kKeepAlive = std::chrono::milliseconds(5000);   // a closed page is noticed

void SendJson(Response& res, const nlohmann::json& j) {
  res.set_header("Cache-Control", "no-store");
  res.set_content(j.dump(), "application/json");
}

void Refuse(Response& res, int status, const std::string& why) {
  res.status = status;
  res.set_content(why + "\n", "text/plain; charset=utf-8");
}

// The integer query parameter `key`, or nullopt if absent or not a number.
std::optional<long long> IntParam(const Request& req, const char* key) {
  if (!req.has_param(key)) return std::nullopt;
  const std::string v = req.get_param_value(key);
  long long out = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
  if (r.ec != std::errc() || r.ptr != v.data() + v.size()) return std::nullopt;
  return out;
}

void SendFile(Response& res, const fs::path& file) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec) return Refuse(res, 404, "not found");
  auto in = std::make_shared<std::ifstream>(file, std::ios::binary);
  if (!*in) return Refuse(res, 404, "not readable");
  res.set_content_provider(size,
                           web::ContentTypeFor(file.filename().string()),
                           [in](size_t offset, size_t length, httplib::DataSink& sink) {
                             std::vector<char> buf(std::min<size_t>(length, 1 << 16));
                             in->seekg(static_cast<std::streamoff>(offset));
                             in->read(buf.data(), static_cast<std::streamsize>(buf.size()));
                             const auto n = static_cast<size_t>(in->gcount());
                             return n > 0 && sink.write(buf.data(), n);
                           });
}

}  // namespace

std::optional<fs::path> ResolveInFolder(const fs::path& root, const std::string& relative) {
  if (relative.empty() || relative.size() > 1024) return std::nullopt;
  for (char c : relative)
    if (c == '\0' || c == '\\' || c == '%') return std::nullopt;
  const fs::path p(relative);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) return std::nullopt;
  for (const auto& part : p)
    if (part == "..") return std::nullopt;
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return std::nullopt;
  const fs::path full = fs::weakly_canonical(base / p, ec);
  if (ec) return std::nullopt;
  const fs::path inside = full.lexically_relative(base);
  if (inside.empty() || *inside.begin() == ".." || inside.is_absolute()) return std::nullopt;
  return full;
}

LiveServer::LiveServer(LiveState* state, fs::path root, const ServerOptions& options)
    : state_(state),
      root_(std::move(root)),
      options_(options),
      server_(std::make_unique<httplib::Server>()) {
  // Pages keep connections open (one event stream each, plus keep-alive fetches): more threads
  // than httplib's default eight, so that a second page is never starved.
  server_->new_task_queue = [] { return new httplib::ThreadPool(32); };
  server_->set_keep_alive_timeout(2);
  // httplib's default sets SO_REUSEPORT, with which a second povscan on the same port would
  // silently share it (the kernel spreading pages over both). SO_REUSEADDR alone: a busy port is
  // an error, a port left in TIME_WAIT by the last run is not.
  server_->set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  Route();
  const std::string where = Str(options.address, ":", options.port);
  if (options.port == 0) {
    port_ = server_->bind_to_any_port(options.address);
  } else {
    port_ = server_->bind_to_port(options.address, options.port) ? options.port : -1;
  }
  POVSCAN_THROW_UNLESS(port_ > 0,
                       where,
                       "cannot listen there (port in use, or no such address): choose another "
                       "port (--live PORT, --port PORT) or address");
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() does nothing until the loop runs: wait for it, so that Stop() always ends it.
  for (int i = 0; i < 1000 && !server_->is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

LiveServer::~LiveServer() { Stop(); }

std::string LiveServer::url() const { return Str("http://", options_.address, ":", port_, "/"); }

void LiveServer::Stop() {
  if (stopping_.exchange(true)) return;
  state_->WakeAll();
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

void LiveServer::Route() {
  RoutePage();
  RouteScan();
  RouteImages();
  RouteFiles();
  RouteEvents();
}

void LiveServer::RoutePage() {
  httplib::Server& s = *server_;
  auto asset = [](const std::string& name, Response& res) {
    const web::Asset* a = web::FindAsset(name);
    if (!a) return Refuse(res, 404, "not found");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(std::string(a->data), web::ContentTypeFor(name));
  };
  s.Get("/", [asset](const Request&, Response& res) { asset("viewer.html", res); });
  s.Get("/favicon.ico", [](const Request&, Response& res) { res.status = 204; });
  s.Get(R"(/([A-Za-z.]+\.(html|css|js)))",
        [asset](const Request& req, Response& res) { asset(req.matches[1], res); });
}

void LiveServer::RouteScan() {
  httplib::Server& s = *server_;
  s.Get("/api/info", [this](const Request&, Response& res) { SendJson(res, state_->Info()); });
  s.Get("/api/state",
        [this](const Request&, Response& res) { SendJson(res, state_->StateJson()); });
  s.Get("/api/path", [this](const Request&, Response& res) { SendJson(res, state_->PathJson()); });
  s.Get("/api/points", [this](const Request& req, Response& res) {
    const auto from = IntParam(req, "from");
    const auto gen = IntParam(req, "generation");
    if (!from || *from < 0) return Refuse(res, 400, "from: expected a point index");
    size_t total = 0;
    uint64_t generation = gen ? static_cast<uint64_t>(*gen) : ~uint64_t{0};
    const auto points =
        state_->Points(static_cast<size_t>(*from), kMaxPointsPerAnswer, &total, &generation);
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Points-Total", std::to_string(total));
    res.set_header("X-Points-Generation", std::to_string(generation));
    res.set_content(std::string(reinterpret_cast<const char*>(points.data()),
                                points.size() * sizeof(web::PointRecord)),
                    "application/octet-stream");
  });
}

void LiveServer::RouteImages() {
  httplib::Server& s = *server_;
  s.Get("/api/latest", [this](const Request& req, Response& res) {
    const auto camera = IntParam(req, "camera");
    const auto p = camera ? state_->Latest(static_cast<int>(*camera)) : std::nullopt;
    if (!p) return Refuse(res, 404, "no image from that camera yet");
    SendJson(res, p->ToJson());
  });
  s.Get("/api/profile", [this](const Request& req, Response& res) {
    const auto id = IntParam(req, "image");
    const auto p = id ? state_->Profile(static_cast<int>(*id)) : std::nullopt;
    if (!p) return Refuse(res, 404, "no profile kept for that image (a newer one replaced it)");
    SendJson(res, p->ToJson());
  });
  s.Get("/api/image", [this](const Request& req, Response& res) {
    const auto id = IntParam(req, "image");
    const auto im = id ? state_->Image(static_cast<int>(*id)) : std::nullopt;
    if (!im) return Refuse(res, 404, "no such image");
    try {
      const auto png = web::DisplayPng(im->file, im->first_row, im->last_row);
      res.set_header("Cache-Control", "max-age=3600");
      res.set_content(std::string(png.begin(), png.end()), "image/png");
    } catch (const Error& e) {
      Refuse(res, 404, e.what());
    }
  });
}

void LiveServer::RouteFiles() {
  httplib::Server& s = *server_;
  s.Get("/api/frame", [this](const Request& req, Response& res) {
    const auto index = IntParam(req, "index");
    const auto f = index ? state_->FrameJson(static_cast<int>(*index)) : std::nullopt;
    if (!f) return Refuse(res, 404, "no such frame");
    SendJson(res, *f);
  });
  s.Get("/api/coverage.png", [this](const Request&, Response& res) {
    const auto png = state_->CoveragePng();
    if (png.empty()) return Refuse(res, 404, "no coverage map (yet)");
    res.set_header("Cache-Control", "no-store");
    res.set_content(std::string(png.begin(), png.end()), "image/png");
  });
  s.Get("/api/report", [this](const Request&, Response& res) {
    const fs::path file = state_->ReportFile();
    if (file.empty()) return Refuse(res, 404, "no report yet");
    SendFile(res, file);
  });
  s.Get(R"(/files/(.*))", [this](const Request& req, Response& res) {
    const auto file = ResolveInFolder(root_, req.matches[1]);
    if (!file) return Refuse(res, 403, "refused: only files inside the scan folder are served");
    std::error_code ec;
    if (!fs::is_regular_file(*file, ec)) return Refuse(res, 404, "not found");
    SendFile(res, *file);
  });
}

void LiveServer::RouteEvents() {
  httplib::Server& s = *server_;
  s.Get("/api/events", [this](const Request&, Response& res) {
    if (streams_ >= options_.max_event_streams)
      return Refuse(res, 503, "too many pages open on this scan");
    ++streams_;
    auto sent = std::make_shared<uint64_t>(0);
    auto quiet =
        std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
    res.set_header("Cache-Control", "no-store");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, sent, quiet](size_t, httplib::DataSink& sink) {
          if (stopping_) return false;
          const uint64_t v = state_->WaitForChange(*sent, std::chrono::milliseconds(1000));
          if (stopping_) return false;
          const auto now = std::chrono::steady_clock::now();
          std::string msg;
          if (v != *sent) {
            *sent = v;
            msg = "event: state\ndata: " + state_->StateJson().dump() + "\n\n";
          } else if (now - *quiet >= kKeepAlive) {
            msg = ": keep-alive\n\n";
          }
          if (msg.empty()) return true;
          *quiet = now;
          if (!sink.write(msg.data(), msg.size())) return false;
          std::this_thread::sleep_for(kEventPeriod);  // coalesce: this page's thread only
          return true;
        },
        [this](bool) { --streams_; });
  });
}

}  // namespace povscan::live
