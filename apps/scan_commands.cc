// scan, render, reconstruct.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/jobs.h"
#include "pipeline/shard_merge.h"

namespace povscan::apps {

namespace {

struct ScanArgs {
  std::string config, dir;
  std::vector<std::string> dirs;  ///< reconstruct: one scan folder, or shard folders to merge.
  ScanFlags flags;
  LiveFlags live;
  CLI::App* sub{nullptr};  ///< The subcommand the flags belong to.
};

}  // namespace

void AddScanCommands(Commands& commands) {
  auto a = std::make_shared<ScanArgs>();
  CLI::App* scan =
      commands.Add("scan", "Render every pose of CONFIG and reconstruct the cloud", [a] {
        const auto options = ToScanOptions(a->flags, *a->sub);
        const auto live = ToLiveOptions(a->live, *a->sub);
        const auto config = pipeline::LoadSceneConfig(a->config, options.limits);
        if (live) {
          live::LiveScan(config, a->dir, options, *live, std::cout, std::cerr);
        } else {
          std::cout << pipeline::Scan(config, a->dir, options).BriefReport(a->dir);
        }
        return 0;
      });
  a->sub = scan;
  scan->add_option("CONFIG", a->config, "Scene file (YAML)")->required();
  scan->add_option("-o,--out", a->dir, "Output folder")->required();
  AddRenderFlags(scan, &a->flags);
  AddAnalysisFlags(scan, &a->flags);
  AddLimitFlag(scan, &a->flags.limits);
  scan->add_option(
      "--sync",
      a->flags.sync,
      "Frame poses from: 'planned' (default) or 'tcp' (the LOC/FIN chain on loopback)");
  scan->add_option("--latch-mode", a->flags.latch_mode, "With --sync tcp: interrupt | react | sig");
  scan->add_flag(
      "--no-interpolation", a->flags.no_interpolation, "With --sync tcp: no pose interpolation");
  AddLiveFlags(scan, &a->live);

  auto r = std::make_shared<ScanArgs>();
  CLI::App* render = commands.Add("render", "Render every pose of CONFIG into DIR", [r] {
    const auto options = ToScanOptions(r->flags, *r->sub);
    const auto summary =
        pipeline::RenderScan(pipeline::LoadSceneConfig(r->config, options.limits), r->dir, options);
    std::cout << pipeline::RenderBrief(summary, r->dir);
    return 0;
  });
  r->sub = render;
  render->add_option("CONFIG", r->config, "Scene file (YAML)")->required();
  render->add_option("-o,--out", r->dir, "Output folder")->required();
  AddRenderFlags(render, &r->flags);
  render->add_flag("-q,--quiet", r->flags.quiet, "No progress bar");
  AddLimitFlag(render, &r->flags.limits);
  render->add_option("--shard",
                     r->flags.shard,
                     "K/N: render only shard K (0-based) of N, the frames f with f mod N = K "
                     "(merge the N folders with: povscan reconstruct SHARD_DIR... -o DIR)");

  auto c = std::make_shared<ScanArgs>();
  CLI::App* recon = commands.Add(
      "reconstruct", "Rebuild the cloud from the images in DIR, or merge shard folders", [c] {
        const auto options = ToScanOptions(c->flags, *c->sub);
        if (c->dir.empty()) {
          if (c->dirs.size() > 1)
            throw Error("--out", Str("merging ", c->dirs.size(), " shard folders needs -o DIR"));
          const auto s = pipeline::ReconstructScan(c->dirs[0], options);
          std::cout << s.BriefReport() << "wrote " << c->dirs[0] << "/cloud.ply and " << c->dirs[0]
                    << "/report.json\n";
          return 0;
        }
        const std::vector<std::filesystem::path> shards(c->dirs.begin(), c->dirs.end());
        std::cout << pipeline::MergeShards(shards, c->dir, options).BriefReport(c->dir);
        return 0;
      });
  c->sub = recon;
  recon
      ->add_option("DIR",
                   c->dirs,
                   "A folder written by render or scan; or, with -o, the shard "
                   "folders of 'render --shard K/N' to merge")
      ->required();
  recon->add_option(
      "-o,--out", c->dir, "Merge the shard folders DIR... into this folder and reconstruct it");
  AddAnalysisFlags(recon, &c->flags);
  AddLimitFlag(recon, &c->flags.limits);
}

}  // namespace povscan::apps
