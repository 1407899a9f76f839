// scan, render, reconstruct.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "pipeline/jobs.h"

namespace povscan::apps {

namespace {

struct ScanArgs {
  std::string config, dir;
  ScanFlags flags;
  CLI::App* sub{nullptr};  ///< The subcommand the flags belong to.
};

}  // namespace

void AddScanCommands(Commands& commands) {
  auto a = std::make_shared<ScanArgs>();
  CLI::App* scan =
      commands.Add("scan", "Render every pose of CONFIG and reconstruct the cloud", [a] {
        const auto outcome = pipeline::Scan(
            pipeline::LoadSceneConfig(a->config), a->dir, ToScanOptions(a->flags, *a->sub));
        std::cout << outcome.BriefReport(a->dir);
        return 0;
      });
  a->sub = scan;
  scan->add_option("CONFIG", a->config, "Scene file (YAML)")->required();
  scan->add_option("-o,--out", a->dir, "Output folder")->required();
  AddRenderFlags(scan, &a->flags);
  AddAnalysisFlags(scan, &a->flags);
  scan->add_option(
      "--sync",
      a->flags.sync,
      "Frame poses from: 'planned' (default) or 'tcp' (the LOC/FIN chain on loopback)");
  scan->add_option("--latch-mode", a->flags.latch_mode, "With --sync tcp: interrupt | react | sig");
  scan->add_flag(
      "--no-interpolation", a->flags.no_interpolation, "With --sync tcp: no pose interpolation");

  auto r = std::make_shared<ScanArgs>();
  CLI::App* render = commands.Add("render", "Render every pose of CONFIG into DIR", [r] {
    const auto summary = pipeline::RenderScan(
        pipeline::LoadSceneConfig(r->config), r->dir, ToScanOptions(r->flags, *r->sub));
    std::cout << pipeline::RenderBrief(summary, r->dir);
    return 0;
  });
  r->sub = render;
  render->add_option("CONFIG", r->config, "Scene file (YAML)")->required();
  render->add_option("-o,--out", r->dir, "Output folder")->required();
  AddRenderFlags(render, &r->flags);
  render->add_flag("-q,--quiet", r->flags.quiet, "No progress bar");

  auto c = std::make_shared<ScanArgs>();
  CLI::App* recon = commands.Add("reconstruct", "Rebuild the cloud from the images in DIR", [c] {
    const auto s = pipeline::ReconstructScan(c->dir, ToScanOptions(c->flags, *c->sub));
    std::cout << s.BriefReport() << "wrote " << c->dir << "/cloud.ply and " << c->dir
              << "/report.json\n";
    return 0;
  });
  c->sub = recon;
  recon->add_option("DIR", c->dir, "A folder written by render or scan")->required();
  AddAnalysisFlags(recon, &c->flags);
}

}  // namespace povscan::apps
