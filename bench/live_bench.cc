// live_bench DIR [REPEATS]: the live view's cost on a scan's own work, measured where it is paid.
// `povscan reconstruct` streams a rendered folder's images through extraction, triangulation and
// the truth with every observer; this runs it REPEATS times (default 3) without the live view and
// with its observer and server (no page connected), alternating in one process so that both see
// the same machine load, and prints both times and their ratio. DIR is a folder `povscan scan`
// wrote (e.g. out/step_block); its cloud.ply and reports are rewritten (report.html is not).

#include <chrono>
#include <cstdlib>
#include <iostream>

#include "live/live_observer.h"
#include "live/live_server.h"
#include "pipeline/scan_job.h"

int main(int argc, char** argv) {
  using namespace povscan;
  if (argc < 2) {
    std::cerr << "usage: live_bench DIR [REPEATS]\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const auto config = pipeline::LoadSceneConfig(pipeline::ReadSession(dir).config);
  double off = 0, on = 0;
  size_t points = 0, shown = 0;
  for (int r = 0; r < repeats; ++r)
    for (bool live : {false, true}) {
      pipeline::ScanOptions o;
      o.progress = false;
      o.html_report = false;
      live::LiveState state;
      live::LiveObserver observer(&state, config.coverage.sample_step_mm);
      std::optional<live::LiveServer> server;
      if (live) {
        server.emplace(&state, dir, live::ServerOptions{"127.0.0.1", 0});
        o.observers.push_back(&observer);
      }
      const auto t0 = std::chrono::steady_clock::now();
      const auto s = pipeline::ReconstructScan(dir, o);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      (live ? on : off) += t;
      points = s.points;
      if (live) shown = state.StateJson()["display"]["points"];
      std::cout << (live ? "live" : "off ") << " run " << r << ": " << t << " s\n";
    }
  std::cout << "reconstruct of " << points << " points (" << shown
            << " on the live page): " << off / repeats << " s without the live view, "
            << on / repeats << " s with it (" << on / off << " x)\n";
  return 0;
}
