#pragma once
// The povscan command line: every subcommand is registered by one Add*Commands function, which
// declares its flags and the function that runs it. Runners only turn flags into pipeline
// options, call one pipeline entry point and print its summary; main() parses, runs the parsed
// subcommand and is the one place (with tests) that catches povscan::Error.

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "live/live_job.h"
#include "pipeline/scan_job.h"

namespace povscan::apps {

/// Runs a parsed subcommand and returns the process's exit code.
using Runner = std::function<int()>;

/// The program's subcommands and their runners.
class Commands {
 public:
  /// Registers on `app`.
  explicit Commands(CLI::App& app) : app_(app) {}
  /// The top-level app, to add subcommands with subcommands of their own.
  CLI::App& app() { return app_; }
  /// Adds subcommand `name` under `parent` (the top-level app if null), run by `run`.
  CLI::App* Add(const std::string& name,
                const std::string& help,
                Runner run,
                CLI::App* parent = nullptr);
  /// Runs the subcommand that was parsed; 2 if none was (CLI11 has reported it).
  int RunParsed() const;

 private:
  CLI::App& app_;
  std::vector<std::pair<CLI::App*, Runner>> commands_;
};

/// Flags shared by the commands that scan or reconstruct, as given.
struct ScanFlags {
  std::string extractor;            ///< --extractor NAME ("" = the scene's).
  bool no_truth{false};             ///< --no-truth
  std::string robust;               ///< --robust on|off (empty: the scene's robust.enabled)
  bool quiet{false};                ///< -q, --quiet
  int processes{0};                 ///< -j N (0 = default)
  int max_frames{0};                ///< --max-frames N (0 = all)
  bool full_frame{false};           ///< --full-frame
  int overview{-1};                 ///< --overview N (-1 = the scene's)
  std::string sync, latch_mode;     ///< --sync planned|tcp, --latch-mode M
  bool no_interpolation{false};     ///< --no-interpolation
  std::vector<std::string> limits;  ///< --limit KIND=N, repeatable
  std::string calibration;          ///< --calibration FILE ("" = the true probe).
  std::string shard;                ///< render --shard K/N ("" = the whole scan).
};

/// The live view's flags, as given.
struct LiveFlags {
  std::string port;                  ///< --live [PORT] ("" = the default port).
  std::string address{"127.0.0.1"};  ///< --live-address ADDR
  double linger{-1};                 ///< --live-linger S (-1: until Ctrl-C)
};

/// Adds --extractor, --calibration, --no-truth and -q to `sub`, stored in `flags`.
void AddAnalysisFlags(CLI::App* sub, ScanFlags* flags);
/// Adds -j, --max-frames, --full-frame and --overview to `sub`.
void AddRenderFlags(CLI::App* sub, ScanFlags* flags);
/// Adds --limit KIND=N (repeatable) to `sub`: raises one work limit (core/work_limits.h).
void AddLimitFlag(CLI::App* sub, std::vector<std::string>* limits);
/// The default work limits raised by `--limit` values; throws Error naming --limit.
WorkLimits ToWorkLimits(const std::vector<std::string>& limits);
/// The pipeline options `flags` ask for; throws Error naming a flag with a bad value.
pipeline::ScanOptions ToScanOptions(const ScanFlags& flags, const CLI::App& sub);

/// Adds --live [PORT], --live-address and --live-linger to `sub`.
void AddLiveFlags(CLI::App* sub, LiveFlags* flags);
/// The live view's options if --live was given; throws Error naming a flag with a bad value.
std::optional<live::LiveOptions> ToLiveOptions(const LiveFlags& flags, const CLI::App& sub);

/// scan, render, reconstruct.
void AddScanCommands(Commands& commands);
/// robot fk, robot ik, probe-info.
void AddRobotCommands(Commands& commands);
/// latch-server, controller-sim, sync-study.
void AddSyncCommands(Commands& commands);
/// validate, plan, compare-strategies.
void AddStudyCommands(Commands& commands);
/// machine, depthmap.
void AddMachineCommands(Commands& commands);
/// view.
void AddLiveCommands(Commands& commands);
/// slurm (a scan as a Slurm job array plus its merge).
void AddClusterCommands(Commands& commands);
/// calibrate.
void AddCalibCommands(Commands& commands);
/// dataset, score.
void AddDatasetCommands(Commands& commands);
/// make-parts, parts-study.
void AddPartsCommands(Commands& commands);

}  // namespace povscan::apps
