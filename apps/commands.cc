#include "apps/commands.h"

#include "core/error.h"
#include "image_proc/stripe_extractor.h"
#include "scene_gen/shard.h"

namespace povscan::apps {

CLI::App* Commands::Add(const std::string& name,
                        const std::string& help,
                        Runner run,
                        CLI::App* parent) {
  CLI::App* sub = (parent ? parent : &app_)->add_subcommand(name, help);
  commands_.emplace_back(sub, std::move(run));
  return sub;
}

int Commands::RunParsed() const {
  for (const auto& [sub, run] : commands_)
    if (sub->parsed()) return run();
  return 2;
}

void AddAnalysisFlags(CLI::App* sub, ScanFlags* f) {
  sub->add_option("--extractor",
                  f->extractor,
                  "Stripe extractor: " + ListNames(image_proc::MethodNames()) +
                      ":PATH.so (a plug-in, docs/plugins.md) (default: the scene's extractor)");
  sub->add_option("--calibration",
                  f->calibration,
                  "Reconstruct with this calibration.yaml (povscan calibrate) instead of the true "
                  "probe; images are still rendered with the true one");
  sub->add_flag("--no-truth", f->no_truth, "Skip the ground-truth comparison");
  sub->add_option("--robust",
                  f->robust,
                  "on | off: the robust reconstruction (stripe quality checks, candidate "
                  "selection, two-camera check; docs/robust.md) (default: the scene's "
                  "robust.enabled, on)");
  sub->add_flag("-q,--quiet", f->quiet, "No progress bar");
}

void AddRenderFlags(CLI::App* sub, ScanFlags* f) {
  sub->add_option("-j,--processes", f->processes, "povray processes at once (default: 8 per core)");
  sub->add_option("--max-frames", f->max_frames, "Plan and render only the first N frames");
  sub->add_flag(
      "--full-frame", f->full_frame, "Render every sensor row, not just the window of interest");
  sub->add_option("--overview",
                  f->overview,
                  "One overview picture (fixed third camera: arm, probe, sheet, part) per N "
                  "frames into DIR/overview; 0: none (default: the scene's overview.every)");
}

void AddLimitFlag(CLI::App* sub, std::vector<std::string>* limits) {
  std::string kinds;
  for (WorkKind k : AllWorkKinds())
    kinds += (kinds.empty() ? "" : ", ") + std::string(WorkKindName(k));
  sub->add_option(
         "--limit",
         *limits,
         "Raise a work limit, KIND=N (" + kinds + "; defaults in docs/reliability.md); repeatable")
      ->take_all();
}

WorkLimits ToWorkLimits(const std::vector<std::string>& limits) {
  WorkLimits l;
  for (const auto& text : limits) ParseWorkLimit(text, "--limit", &l);
  return l;
}

pipeline::ScanOptions ToScanOptions(const ScanFlags& f, const CLI::App& sub) {
  pipeline::ScanOptions o;
  o.limits = ToWorkLimits(f.limits);
  o.progress = !f.quiet;
  o.ground_truth = !f.no_truth;
  o.full_frame = f.full_frame;
  if (!f.robust.empty()) {
    POVSCAN_THROW_UNLESS(f.robust == "on" || f.robust == "off",
                         "--robust",
                         "unknown value '",
                         f.robust,
                         "'; expected on | off");
    o.robust = f.robust == "on";
  }
  if (!f.extractor.empty()) {
    const auto choice = image_proc::ParseExtractor(f.extractor, "--extractor");
    o.extractor = choice.method;
    o.extractor_plugin = choice.plugin;
  }
  if (!f.calibration.empty()) o.calibration = f.calibration;
  if (f.processes < 0) throw Error("--processes", Str("must be >= 0, got ", f.processes));
  if (f.processes > 0) o.processes = f.processes;
  if (f.max_frames < 0) throw Error("--max-frames", Str("must be >= 0, got ", f.max_frames));
  if (f.max_frames > 0) o.max_frames = f.max_frames;
  const bool overview_given = sub.get_option_no_throw("--overview") && sub.count("--overview");
  if (f.overview < -1 || (f.overview < 0 && overview_given))
    throw Error("--overview", Str("must be >= 0, got ", f.overview));
  if (f.overview >= 0) o.overview_every = f.overview;
  if (!f.sync.empty() && f.sync != "tcp" && f.sync != "planned")
    throw Error("--sync", Str("unknown value '", f.sync, "'; expected planned | tcp"));
  o.sync_tcp = f.sync == "tcp";
  if (!f.latch_mode.empty()) o.latch_mode = sync::ParseLatchMode(f.latch_mode, "--latch-mode");
  if (f.no_interpolation) o.interpolate = false;
  if ((o.latch_mode || f.no_interpolation) && !o.sync_tcp)
    throw Error("--latch-mode", "needs --sync tcp");
  if (!f.shard.empty()) o.shard = scene_gen::ParseShard(f.shard, "--shard");
  return o;
}

}  // namespace povscan::apps
