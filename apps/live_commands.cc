// The live view's flags on `scan` (--live [PORT], --live-address, --live-linger) and `view`.

#include <charconv>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "live/live_job.h"

namespace povscan::apps {

namespace {

int ParsePort(const std::string& text, const std::string& flag) {
  if (text.empty()) return live::kDefaultPort;
  int port = -1;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), port);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || port < 0 || port > 65535)
    throw Error(flag, Str("expected a port 0-65535 (0: any free port), got '", text, "'"));
  return port;
}

void CheckLinger(double linger, const std::string& flag) {
  if (linger < -1 || (linger > -1 && linger < 0))
    throw Error(flag, Str("expected seconds >= 0 (or -1: until Ctrl-C), got ", linger));
}

struct ViewArgs {
  std::string dir, port, address{"127.0.0.1"};
  double linger{-1};
};

}  // namespace

void AddLiveFlags(CLI::App* sub, LiveFlags* f) {
  sub->add_option("--live",
                  f->port,
                  "Watch the scan in a browser: serve the live view on 127.0.0.1:PORT (default " +
                      std::to_string(live::kDefaultPort) + "; 0: any free port)")
      ->expected(0, 1);
  sub->add_option("--live-address",
                  f->address,
                  "With --live: listen on this address instead of 127.0.0.1 (e.g. 0.0.0.0 for "
                  "other machines; the scan folder becomes visible to them)");
  sub->add_option("--live-linger",
                  f->linger,
                  "With --live: serve the finished scan this many seconds, then exit (default: "
                  "until Ctrl-C)");
}

std::optional<live::LiveOptions> ToLiveOptions(const LiveFlags& f, const CLI::App& sub) {
  const bool on = sub.count("--live") > 0;
  if (!on) {
    if (sub.count("--live-address") || sub.count("--live-linger"))
      throw Error(sub.count("--live-address") ? "--live-address" : "--live-linger", "needs --live");
    return std::nullopt;
  }
  CheckLinger(f.linger, "--live-linger");
  live::LiveOptions o;
  o.server.port = ParsePort(f.port, "--live");
  o.server.address = f.address;
  o.linger_s = f.linger;
  return o;
}

void AddLiveCommands(Commands& commands) {
  auto v = std::make_shared<ViewArgs>();
  CLI::App* view =
      commands.Add("view", "Serve a finished scan folder in the browser, with a frame slider", [v] {
        live::LiveOptions o;
        o.server.port = ParsePort(v->port, "--port");
        o.server.address = v->address;
        CheckLinger(v->linger, "--linger");
        o.linger_s = v->linger;
        live::ServeFolder(v->dir, o, std::cerr);
        return 0;
      });
  view->add_option("DIR", v->dir, "A folder written by scan or reconstruct")->required();
  view->add_option("--port",
                   v->port,
                   "Port (default " + std::to_string(live::kDefaultPort) + "; 0: any free port)");
  view->add_option("--address", v->address, "Listen on this address (default 127.0.0.1)");
  view->add_option(
      "--linger", v->linger, "Serve this many seconds, then exit (default: until Ctrl-C)");
}

}  // namespace povscan::apps
