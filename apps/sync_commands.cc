// latch-server, controller-sim, sync-study.

#include <fstream>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/sync_run.h"
#include "pipeline/sync_study.h"
#include "sync/latching_server.h"

namespace povscan::apps {

namespace {

struct ServerArgs {
  sync::LatchServerParams params;
  std::string out_csv, byte_order{"big"};
  bool once{false};
};

int RunServer(ServerArgs& a) {
  a.params.out_csv = a.out_csv;
  a.params.order = sync::ParseByteOrder(a.byte_order, "--byte-order");
  if (a.params.port < 0 || a.params.port > 65535)
    throw Error("--port", Str("must be 0-65535, got ", a.params.port));
  sync::LatchingServer srv(a.params);
  std::cerr << "latch-server: listening on " << a.params.address << ":" << srv.port() << "\n";
  srv.Serve(a.once, [](const sync::SessionSummary& s) { std::cout << s.Report() << std::endl; });
  return 0;
}

struct SimArgs {
  std::string config, host{"127.0.0.1"}, latch_mode;
  int port{0};
  double time_scale{1};
  std::vector<std::string> limits;
};

int RunSim(const SimArgs& a) {
  const auto cfg = pipeline::LoadSceneConfig(a.config, ToWorkLimits(a.limits));
  sync::ControllerParams cp = cfg.controller;
  if (!a.latch_mode.empty()) cp.mode = sync::ParseLatchMode(a.latch_mode, "--latch-mode");
  if (a.time_scale < 0) throw Error("--time-scale", Str("must be >= 0, got ", a.time_scale));
  cp.time_scale = a.time_scale;
  const RayCaster truth(cfg.workpiece);
  const auto st = pipeline::RunControllerSim(pipeline::PlanFor(cfg, truth), cp, a.host, a.port);
  std::cout << "controller-sim (" << sync::LatchModeName(cp.mode) << "): " << st.triggers
            << " pulses, " << st.latched << " latched, " << st.overflows << " dropped (ring full), "
            << st.sent << " packets sent, then FIN\n";
  return 0;
}

struct StudyArgs {
  std::string config, dir;
  bool quiet{false};
  std::vector<std::string> limits;
};

int RunStudy(const StudyArgs& a) {
  pipeline::SyncStudyOptions so;
  so.progress = !a.quiet;
  const auto rows = pipeline::RunSyncStudy(
      pipeline::LoadSceneConfig(a.config, ToWorkLimits(a.limits)), a.dir, so);
  std::ifstream md(std::filesystem::path(a.dir) / "sync_study.md");
  std::cout << md.rdbuf() << "wrote " << a.dir << "/sync_study.{csv,md,png}\n";
  return rows.empty() ? 2 : 0;
}

}  // namespace

void AddSyncCommands(Commands& commands) {
  auto s = std::make_shared<ServerArgs>();
  CLI::App* server = commands.Add("latch-server",
                                  "Run the Encoder Latching Server (LOC/FIN over TCP)",
                                  [s] { return RunServer(*s); });
  server->add_option("--port", s->params.port, "TCP port (0 = any free port)")->required();
  server->add_option("--out", s->out_csv, "CSV of latched locations (session n > 1: NAME.n.csv)")
      ->required();
  server->add_option("--address", s->params.address, "Listen address (default 127.0.0.1)");
  server->add_option("--byte-order", s->byte_order, "big (V+ default) | little");
  server->add_option(
      "--timeout", s->params.receive_timeout_s, "Close a silent connection after S seconds");
  server->add_flag("--once", s->once, "Exit after the first session");

  auto m = std::make_shared<SimArgs>();
  CLI::App* sim = commands.Add("controller-sim",
                               "Simulate the V+ controller following CONFIG's scan path",
                               [m] { return RunSim(*m); });
  sim->add_option("CONFIG", m->config, "Scene file (YAML)")->required();
  sim->add_option("--port", m->port, "Latching server port")->required();
  sim->add_option("--host", m->host, "Latching server address (default 127.0.0.1)");
  sim->add_option("--latch-mode", m->latch_mode, "interrupt | react | sig (default: the config's)");
  sim->add_option(
      "--time-scale", m->time_scale, "1 = real time (default), 10 = ten times faster, 0 = unpaced");
  AddLimitFlag(sim, &m->limits);

  auto y = std::make_shared<StudyArgs>();
  CLI::App* study = commands.Add("sync-study",
                                 "Registration error per latching mode, speed and interpolation",
                                 [y] { return RunStudy(*y); });
  study->add_option("CONFIG", y->config, "Scene file (YAML)")->required();
  study->add_option("-o,--out", y->dir, "Output folder")->required();
  study->add_flag("-q,--quiet", y->quiet, "No progress lines");
  AddLimitFlag(study, &y->limits);
}

}  // namespace povscan::apps
