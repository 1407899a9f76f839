// povscan: the command-line program. Thin: parses flags, calls pipeline/, prints, and is the one
// place (with tests) that catches povscan::Error.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iomanip>
#include <iostream>

#include "core/error.h"
#include "core/probe.h"
#include "pipeline/scan_job.h"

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
  int processes = 0, max_frames = 0;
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
  auto* render = app.add_subcommand("render", "Render every pose of CONFIG into DIR");
  render->add_option("CONFIG", config, "Scene file (YAML)")->required();
  render->add_option("-o,--out", dir, "Output folder")->required();
  render->add_option("-j,--processes", processes, "povray processes at once (default: 8 per core)");
  render->add_option("--max-frames", max_frames, "Render only the first N frames");
  render->add_flag(
      "--full-frame", full_frame, "Render every sensor row, not just the window of interest");
  render->add_flag("-q,--quiet", quiet, "No progress bar");
  auto* recon = app.add_subcommand("reconstruct", "Rebuild the cloud from the images in DIR");
  recon->add_option("DIR", dir, "A folder written by render or scan")->required();
  add_common(recon);
  std::string probe_file;
  auto* info = app.add_subcommand("probe-info", "Print a probe's field of view and resolution");
  info->add_option("PROBE", probe_file, "Probe file (YAML)")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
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
    if (info->parsed()) {
      PrintProbeInfo(LoadProbe(LoadYamlFile(probe_file)));
      return 0;
    }
    if (scan->parsed() || render->parsed()) {
      const auto cfg = pipeline::LoadSceneConfig(config);
      const auto r = pipeline::RenderScan(cfg, dir, opt);
      std::cout << r.frames << " frames, " << r.images << " images: " << r.stats.rendered
                << " rendered, " << r.stats.reused << " reused, " << std::fixed
                << std::setprecision(1) << r.stats.wall_s << " s\n";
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
