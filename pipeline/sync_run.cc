#include "pipeline/sync_run.h"

#include <future>

#include "core/error.h"

namespace povscan::pipeline {

LatchRun RunLatching(const robot::ScanPlan& plan,
                     const sync::ControllerParams& controller,
                     const std::filesystem::path& csv) {
  sync::LatchServerParams sp;
  sp.out_csv = csv;
  sp.order = controller.order;
  sync::LatchingServer server(sp);
  auto session = std::async(std::launch::async, [&] { return server.ServeOne(); });
  LatchRun run;
  try {
    run.controller = RunControllerSim(plan, controller, "127.0.0.1", server.port());
  } catch (...) {
    server.Stop();
    session.wait();
    throw;
  }
  run.session = session.get();
  run.samples = sync::ReadLatchCsv(csv);
  return run;
}

std::vector<sync::FramePose> FramePoses(const robot::ScanPlan& plan,
                                        const LatchRun& run,
                                        const sync::InterpolationParams& params) {
  const sync::PoseTrack track(run.samples);
  std::vector<sync::FramePose> out;
  out.reserve(plan.frames.size());
  for (const auto& f : plan.frames) out.push_back(track.At(f.time_s, params));
  return out;
}

sync::ControllerStats RunControllerSim(const robot::ScanPlan& plan,
                                       const sync::ControllerParams& controller,
                                       const std::string& host,
                                       int port) {
  std::vector<double> triggers;
  for (const auto& f : plan.frames) triggers.push_back(f.time_s);
  return sync::RunController(
      [&](double t) { return robot::PoseAt(plan, t); }, triggers, controller, host, port);
}

}  // namespace povscan::pipeline
