// povscan: the command-line program. Thin: parses flags, calls pipeline/, prints, and is the one
// place (with tests) that catches povscan::Error.

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>

#include "core/error.h"
#include "core/probe.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/calibrate_job.h"
#include "pipeline/scan_job.h"
#include "pipeline/sync_run.h"
#include "pipeline/sync_study.h"
#include "pipeline/validate_job.h"
#include "robot/kinematics.h"
#include "sync/latching_server.h"

namespace {

using namespace povscan;

void PrintProbeInfo(const Probe& probe) {
  std::cout << std::fixed << std::setprecision(3);
  for (size_t k = 0; k < probe.cameras.size(); ++k) {
    const auto& c = probe.cameras[k];
    const FieldOfView f = ComputeFieldOfView(probe, static_cast<int>(k));
    const VPlusLocation l = ToVPlus(c.X_PC);
    std::cout << c.name << ": " << c.width << "x" << c.height << " px, f = " << c.fx
              << " px, X_PC (V+) = " << FormatVPlus(l, 3) << "\n"
              << "  range " << f.near_mm << " - " << f.far_mm << " mm, line width "
              << f.width_near_mm << " mm at near, " << f.width_far_mm << " mm at far\n"
              << "  apex O' at z = " << f.apex_P.z() << " mm (laser origin O at 0)\n"
              << "  depth resolution " << f.mm_per_px_near << " mm/px at near, " << f.mm_per_px_far
              << " mm/px at far\n";
  }
  std::cout << "frame rate " << probe.timing.MaxFrameRate(probe.cameras[0].height)
            << " fps for the full sensor, up to " << probe.timing.max_fps << " fps\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"povscan: a robot-mounted laser-triangulation scanner simulated with POV-Ray"};
  app.require_subcommand(1);
  std::string config, dir, extractor;
  int processes = 0, max_frames = 0, overview = -1;
  bool no_truth = false, quiet = false, full_frame = false;

  auto add_common = [&](CLI::App* sub) {
    sub->add_option("--extractor", extractor, "Stripe extractor: cog | gaussian | ogorman");
    sub->add_flag("--no-truth", no_truth, "Skip the ground-truth comparison");
    sub->add_flag("-q,--quiet", quiet, "No progress bar");
  };
  auto* scan = app.add_subcommand("scan", "Render every pose of CONFIG and reconstruct the cloud");
  scan->add_option("CONFIG", config, "Scene file (YAML)")->required();
  scan->add_option("-o,--out", dir, "Output folder")->required();
  scan->add_option("-j,--processes", processes, "povray processes at once (default: 8 per core)");
  scan->add_option("--max-frames", max_frames, "Render only the first N frames");
  scan->add_flag(
      "--full-frame", full_frame, "Render every sensor row, not just the window of interest");
  add_common(scan);
  for (auto* sub : {scan}) {
    sub->add_option("--overview",
                    overview,
                    "One overview picture (fixed third camera: arm, probe, sheet, part) per N "
                    "frames into DIR/overview; 0: none (default: the scene's overview.every)");
  }
  auto* render = app.add_subcommand("render", "Render every pose of CONFIG into DIR");
  render->add_option("CONFIG", config, "Scene file (YAML)")->required();
  render->add_option("-o,--out", dir, "Output folder")->required();
  render->add_option("-j,--processes", processes, "povray processes at once (default: 8 per core)");
  render->add_option("--max-frames", max_frames, "Render only the first N frames");
  render->add_flag(
      "--full-frame", full_frame, "Render every sensor row, not just the window of interest");
  render->add_flag("-q,--quiet", quiet, "No progress bar");
  render->add_option("--overview", overview, "As for scan: an overview picture per N frames");
  auto* recon = app.add_subcommand("reconstruct", "Rebuild the cloud from the images in DIR");
  recon->add_option("DIR", dir, "A folder written by render or scan")->required();
  add_common(recon);
  // Calibration (issue #13): calibrate a scene's scanner; reconstruct with an estimate.
  std::string calibration;
  for (auto* sub : {scan, recon})
    sub->add_option("--calibration",
                    calibration,
                    "Reconstruct with this calibration.yaml (povscan calibrate) instead of the "
                    "true probe; images are still rendered with the true one");
  auto* calibrate = app.add_subcommand(
      "calibrate",
      "Calibrate CONFIG's scanner from rendered target images, scored against the truth");
  calibrate->add_option("CONFIG", config, "Calibration config (YAML, see examples/calibrate.yaml)")
      ->required();
  calibrate->add_option("-o,--out", dir, "Output folder")->required();
  calibrate->add_option("-j,--processes", processes, "povray processes at once");
  calibrate->add_flag("-q,--quiet", quiet, "No progress");
  std::string sync_mode, latch_mode;
  bool no_interp = false;
  scan->add_option(
      "--sync",
      sync_mode,
      "Frame poses from: 'planned' (default) or 'tcp' (the LOC/FIN chain on loopback)");
  scan->add_option("--latch-mode", latch_mode, "With --sync tcp: interrupt | react | sig");
  scan->add_flag("--no-interpolation", no_interp, "With --sync tcp: no pose interpolation");

  sync::LatchServerParams server_params;
  std::string out_csv, byte_order = "big";
  bool once = false;
  auto* server =
      app.add_subcommand("latch-server", "Run the Encoder Latching Server (LOC/FIN over TCP)");
  server->add_option("--port", server_params.port, "TCP port (0 = any free port)")->required();
  server->add_option("--out", out_csv, "CSV of latched locations (session n > 1: NAME.n.csv)")
      ->required();
  server->add_option("--address", server_params.address, "Listen address (default 127.0.0.1)");
  server->add_option("--byte-order", byte_order, "big (V+ default) | little");
  server->add_option(
      "--timeout", server_params.receive_timeout_s, "Close a silent connection after S seconds");
  server->add_flag("--once", once, "Exit after the first session");

  std::string host = "127.0.0.1";
  int port = 0;
  double time_scale = 1;
  auto* csim = app.add_subcommand("controller-sim",
                                  "Simulate the V+ controller following CONFIG's scan path");
  csim->add_option("CONFIG", config, "Scene file (YAML)")->required();
  csim->add_option("--port", port, "Latching server port")->required();
  csim->add_option("--host", host, "Latching server address (default 127.0.0.1)");
  csim->add_option("--latch-mode", latch_mode, "interrupt | react | sig (default: the config's)");
  csim->add_option(
      "--time-scale", time_scale, "1 = real time (default), 10 = ten times faster, 0 = unpaced");

  auto* study = app.add_subcommand("sync-study",
                                   "Registration error per latching mode, speed and interpolation");
  study->add_option("CONFIG", config, "Scene file (YAML)")->required();
  study->add_option("-o,--out", dir, "Output folder")->required();
  study->add_flag("-q,--quiet", quiet, "No progress lines");

  auto* validate =
      app.add_subcommand("validate", "Compare stripe extractors with the exact truth over a sweep");
  validate->add_option("CONFIG", config, "Validation file (YAML, a 'validate:' block)")->required();
  validate->add_option("-o,--out", dir, "Output folder")->required();
  validate->add_flag("-q,--quiet", quiet, "No progress lines");

  std::string arm_model = "viper_s650";
  std::vector<double> joints, location;
  std::string strategy;
  auto* plan = app.add_subcommand(
      "plan", "Plan a scan without rendering; predict its coverage with the exact geometry");
  plan->add_option("CONFIG", config, "Scene file (YAML)")->required();
  plan->add_option("--strategy", strategy, "raster | spiral | adaptive")->required();
  plan->add_option("-o,--out", dir, "Output folder (plan.yaml, plan_report.json)")->required();
  auto* compare = app.add_subcommand(
      "compare-strategies", "Scan CONFIG with rasters, the spiral and the adaptive strategy");
  compare->add_option("CONFIG", config, "Scene file (YAML)")->required();
  compare->add_option("-o,--out", dir, "Output folder")->required();
  compare->add_option("-j,--processes", processes, "povray processes at once");
  compare->add_flag("-q,--quiet", quiet, "No progress");
  auto* robot = app.add_subcommand("robot", "Adept Viper kinematics");
  robot->require_subcommand(1);
  auto* fk =
      robot->add_subcommand("fk", "Print the flange's V+ location for joint angles (degrees)");
  fk->add_option("--model", arm_model, "viper_s650 | viper_s850");
  fk->add_option("--joints", joints, "J1 J2 J3 J4 J5 J6 in degrees")->required()->expected(6);
  auto* ik = robot->add_subcommand("ik", "Print every joint solution for a flange V+ location");
  ik->add_option("--model", arm_model, "viper_s650 | viper_s850");
  ik->add_option("--location", location, "X Y Z YAW PITCH ROLL (mm, degrees, Z-Y-Z)")
      ->required()
      ->expected(6);

  std::string probe_file;
  auto* info = app.add_subcommand("probe-info", "Print a probe's field of view and resolution");
  info->add_option("PROBE", probe_file, "Probe file (YAML)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the help or the usage error; a usage error is bad input (exit code 2).
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    pipeline::ScanOptions opt;
    opt.progress = !quiet;
    opt.ground_truth = !no_truth;
    opt.full_frame = full_frame;
    if (!extractor.empty()) opt.extractor = image_proc::ParseMethod(extractor, "--extractor");
    if (processes < 0) throw Error("--processes", Str("must be >= 0, got ", processes));
    if (processes > 0) opt.processes = processes;
    if (max_frames < 0) throw Error("--max-frames", Str("must be >= 0, got ", max_frames));
    if (max_frames > 0) opt.max_frames = max_frames;
    if (overview < -1 ||
        (overview < 0 && (scan->count("--overview") + render->count("--overview"))))
      throw Error("--overview", Str("must be >= 0, got ", overview));
    if (overview >= 0) opt.overview_every = overview;
    if (!sync_mode.empty() && sync_mode != "tcp" && sync_mode != "planned")
      throw Error("--sync", Str("unknown value '", sync_mode, "'; expected planned | tcp"));
    opt.sync_tcp = sync_mode == "tcp";
    if (!latch_mode.empty()) opt.latch_mode = sync::ParseLatchMode(latch_mode, "--latch-mode");
    if (no_interp) opt.interpolate = false;
    if ((opt.latch_mode || no_interp) && scan->parsed() && !opt.sync_tcp)
      throw Error("--latch-mode", "needs --sync tcp");
    if (!calibration.empty()) opt.calibration = calibration;
    if (calibrate->parsed()) {
      pipeline::CalibrateOptions co;
      co.progress = !quiet;
      co.processes = opt.processes;
      const auto s = pipeline::RunCalibration(pipeline::LoadCalibrateConfig(config), dir, co);
      std::cout << s.BriefReport() << "wrote " << dir << "/calibration.yaml, calibration.json and "
                << "calibration.md\n";
      return 0;
    }
    if (server->parsed()) {
      server_params.out_csv = out_csv;
      server_params.order = sync::ParseByteOrder(byte_order, "--byte-order");
      if (server_params.port < 0 || server_params.port > 65535)
        throw Error("--port", Str("must be 0-65535, got ", server_params.port));
      sync::LatchingServer srv(server_params);
      std::cerr << "latch-server: listening on " << server_params.address << ":" << srv.port()
                << "\n";
      srv.Serve(once, [](const sync::SessionSummary& s) { std::cout << s.Report() << std::endl; });
      return 0;
    }
    if (csim->parsed()) {
      const auto cfg = pipeline::LoadSceneConfig(config);
      sync::ControllerParams cp = cfg.controller;
      if (opt.latch_mode) cp.mode = *opt.latch_mode;
      if (time_scale < 0) throw Error("--time-scale", Str("must be >= 0, got ", time_scale));
      cp.time_scale = time_scale;
      const RayCaster truth(cfg.workpiece);
      const auto plan = pipeline::PlanFor(cfg, truth);
      std::vector<double> triggers;
      for (const auto& f : plan.frames) triggers.push_back(f.time_s);
      const auto st = sync::RunController(
          [&](double t) { return robot::PoseAt(plan, t); }, triggers, cp, host, port);
      std::cout << "controller-sim (" << sync::LatchModeName(cp.mode) << "): " << st.triggers
                << " pulses, " << st.latched << " latched, " << st.overflows
                << " dropped (ring full), " << st.sent << " packets sent, then FIN\n";
      return 0;
    }
    if (study->parsed()) {
      pipeline::SyncStudyOptions so;
      so.progress = !quiet;
      const auto rows = pipeline::RunSyncStudy(pipeline::LoadSceneConfig(config), dir, so);
      std::ifstream md(std::filesystem::path(dir) / "sync_study.md");
      std::cout << md.rdbuf() << "wrote " << dir << "/sync_study.{csv,md,png}\n";
      return rows.empty() ? 2 : 0;
    }
    if (fk->parsed()) {
      const auto arm = robot::ArmByName(arm_model, "--model");
      robot::Joints q;
      for (int i = 0; i < 6; ++i) {
        if (!std::isfinite(joints[i])) throw Error("--joints", Str("J", i + 1, " is not finite"));
        q[i] = joints[i];
      }
      std::cout << FormatVPlus(ToVPlus(robot::ForwardKinematics(arm, q)), 4) << "\n";
      return 0;
    }
    if (ik->parsed()) {
      const auto arm = robot::ArmByName(arm_model, "--model");
      for (double v : location)
        if (!std::isfinite(v)) throw Error("--location", "values must be finite");
      const auto sols = robot::InverseKinematics(
          arm,
          ToTransform(
              {location[0], location[1], location[2], location[3], location[4], location[5]}));
      if (sols.empty()) throw Error("--location", "out of reach of " + arm_model);
      std::cout << std::fixed << std::setprecision(4);
      for (const auto& sl : sols) {
        for (double v : sl.q) std::cout << std::setw(10) << v << ' ';
        std::cout << ' ' << sl.branch.Name()
                  << (sl.within_limits ? "  within limits" : "  OUTSIDE limits")
                  << (sl.singular.shoulder ? "  shoulder-singular" : "")
                  << (sl.singular.elbow ? "  elbow-singular" : "")
                  << (sl.singular.wrist ? "  wrist-singular" : "") << "\n";
      }
      return 0;
    }
    if (validate->parsed()) {
      const auto rows = pipeline::RunValidation(config, dir, !quiet);
      std::ifstream md(std::filesystem::path(dir) / "validation.md");
      std::string line;
      for (int i = 0; i < 12 && std::getline(md, line); ++i) std::cout << line << "\n";
      std::cout << "wrote " << dir << "/validation.{csv,md} and plots (" << rows.size()
                << " rows)\n";
      return 0;
    }
    if (info->parsed()) {
      PrintProbeInfo(LoadProbe(LoadYamlFile(probe_file)));
      return 0;
    }
    if (plan->parsed()) {
      std::cout << pipeline::PlanOnly(pipeline::LoadSceneConfig(config), strategy, dir);
      return 0;
    }
    if (compare->parsed()) {
      std::cout << pipeline::CompareStrategies(pipeline::LoadSceneConfig(config), dir, opt);
      return 0;
    }
    if (scan->parsed() || render->parsed()) {
      const auto cfg = pipeline::LoadSceneConfig(config);
      if (cfg.scan.pattern == "adaptive") {
        if (render->parsed())
          throw Error(config, "an adaptive scan plans from its own renders: use 'povscan scan'");
        if (opt.sync_tcp) throw Error("--sync", "not supported with scan.pattern: adaptive");
        if (opt.max_frames)
          throw Error("--max-frames",
                      "not supported with scan.pattern: adaptive (its passes are planned)");
        const auto a = pipeline::RunAdaptiveScan(cfg, dir, opt);
        std::cout << a.BriefReport() << "wrote " << dir << "/cloud.ply and " << dir
                  << "/report.json\n";
        return 0;
      }
      const auto r = pipeline::RenderScan(cfg, dir, opt);
      if (!r.sync_report.empty()) std::cout << r.sync_report << "\n";
      std::cout << r.frames << " frames, " << r.images << " images: " << r.stats.rendered
                << " rendered, " << r.stats.reused << " reused, " << std::fixed
                << std::setprecision(1) << r.stats.wall_s << " s\n";
      std::cout << "min clearance " << std::setprecision(1) << r.clearance.closest.distance_mm
                << " mm (" << r.clearance.closest.body << " to " << r.clearance.closest.obstacle
                << ", " << (r.arm ? "arm and probe" : "probe only") << ", "
                << r.clearance.poses_checked << " poses checked)\n";
      if (r.overview_images > 0)
        std::cout << r.overview_images << " overview pictures in " << dir << "/overview\n";
    }
    if (scan->parsed() || recon->parsed()) {
      const auto s = pipeline::ReconstructScan(dir, opt);
      std::cout << s.BriefReport() << "wrote " << dir << "/cloud.ply and " << dir
                << "/report.json\n";
    }
  } catch (const povscan::Error& e) {
    std::cerr << "povscan: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "povscan: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
