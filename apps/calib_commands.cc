// calibrate.

#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/calibrate_job.h"

namespace povscan::apps {

namespace {

struct CalibArgs {
  std::string config, dir, shard;
  int processes{0};
  bool quiet{false};
};

}  // namespace

void AddCalibCommands(Commands& commands) {
  auto a = std::make_shared<CalibArgs>();
  CLI::App* calibrate = commands.Add(
      "calibrate",
      "Calibrate CONFIG's scanner from rendered target images, scored against the truth",
      [a] {
        if (a->processes < 0) throw Error("--processes", Str("must be >= 0, got ", a->processes));
        pipeline::CalibrateOptions o;
        o.progress = !a->quiet;
        if (a->processes > 0) o.processes = a->processes;
        if (!a->shard.empty()) o.shard = scene_gen::ParseShard(a->shard, "--shard");
        const auto s =
            pipeline::RunCalibration(pipeline::LoadCalibrateConfig(a->config), a->dir, o);
        if (o.shard) {
          std::cout << "rendered shard " << o.shard->Name() << " (" << s.images << " images) into "
                    << a->dir << "; run calibrate without --shard to estimate\n";
          return 0;
        }
        std::cout << s.BriefReport() << "wrote " << a->dir << "/"
                  << (s.calibration.cameras.empty() ? "" : "calibration.yaml, ")
                  << (s.sheet_of_light ? "calibration_sheet_of_light.yaml, " : "")
                  << "calibration.json and calibration.md\n";
        return 0;
      });
  calibrate->add_option("CONFIG", a->config, "Calibration config (YAML, examples/calibrate.yaml)")
      ->required();
  calibrate->add_option("-o,--out", a->dir, "Output folder")->required();
  calibrate->add_option("-j,--processes", a->processes, "povray processes at once");
  calibrate->add_flag("-q,--quiet", a->quiet, "No progress");
  calibrate->add_option("--shard",
                        a->shard,
                        "K/N: only render shard K (0-based) of N of the images; a run without "
                        "--shard then estimates from them all (povscan slurm --job calibrate)");
}

}  // namespace povscan::apps
