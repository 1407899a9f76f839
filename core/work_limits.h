#pragma once
// Bounded work: every plan predicts how much work its configuration asks for (frames, renders,
// passes, grid cells, ...) before it allocates any of it, and refuses past a limit with one line
// naming the key that drives the size, the predicted count and the limit:
//
//   scene.yaml:14 key 'scan.speed': the plan needs 1.6e+13 laser frames, more than the limit of
//   1e+06 (raise it with --limit frames=N)
//
// The limits guard against mistyped or hostile configurations; their defaults are far above what
// the examples need (docs/reliability.md gives each default, what it bounds and why). A
// command-line flag raises them; a scene file cannot, so a hostile file cannot lift its own bounds.

#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/yaml_reader.h"

namespace povscan {

/// What a plan's size is counted in (one limit each).
enum class WorkKind {
  kFrames,       ///< Laser frames of one plan (every pass, every table angle).
  kRenders,      ///< Images povray is asked for (frames x cameras, overviews, validate targets).
  kPasses,       ///< Passes of a raster, spiral turns, stage-1 passes.
  kPathSamples,  ///< Poses sampled along the motion: polyline waypoints, clearance checks.
  kGridCells,    ///< Cells of any grid: heights, planning and stage-1 grids, coverage samples.
  kCandidates,   ///< Passes the adaptive planner predicts (stage 2 and supplementary).
  kCoverCells,   ///< Stage 2's cover search table: candidates x planning-grid cells (a bit each).
  kRayCasts,     ///< Rays the planner and the coverage measure cast to predict and judge.
  kExtractions,  ///< Stripe extractions: validate's conditions x extractors x repeats; a
                 ///< benchmark dataset's images x extractors.
};

/// All kinds, in the order above.
const std::vector<WorkKind>& AllWorkKinds();
/// The kind's name in flags and messages: "frames", "renders", "passes", "path_samples",
/// "grid_cells", "candidates", "cover_cells", "ray_casts", "extractions".
const char* WorkKindName(WorkKind kind);
/// What one unit of the kind is, for messages: "laser frames", "images to render", ...
const char* WorkKindUnit(WorkKind kind);

/// The upper bound of each kind of work one command may plan. Defaults: docs/reliability.md.
struct WorkLimits {
  double frames{5e5};        ///< Laser frames of one plan: ~250 MB planned, ~1 h at 150 Hz.
  double renders{1e6};       ///< Images of one run: ~1 GB of scene texts and cache keys.
  double passes{1e4};        ///< Raster passes or spiral turns, all table angles together.
  double path_samples{2e6};  ///< Waypoints and clearance poses (every 20 ms on transits).
  double grid_cells{1e7};    ///< Cells of one grid (3.2 m square at 1 mm).
  double candidates{1e5};    ///< Stage-2 (or supplementary) candidate passes.
  double cover_cells{1e10};  ///< Stage 2's cover table: 1.25 GB of bits.
  double ray_casts{2e9};     ///< Rays cast to predict passes or judge coverage samples.
  double extractions{5e4};   ///< Validation: conditions x extractors x repeats.

  /// The limit for `kind`.
  double Of(WorkKind kind) const;
  /// The limit for `kind`, to change.
  double& Of(WorkKind kind);
};

/// Applies one `--limit` value, "KIND=N" (e.g. "frames=2e6"), to `limits`; throws Error naming
/// `flag` for an unknown kind or a value that is not a positive finite number.
void ParseWorkLimit(const std::string& text, const std::string& flag, WorkLimits* limits);

/// Where the keys of a loaded scene file came from, so that a check made after loading (a plan
/// too large, say) can name the key's file and line.
class KeySources {
 public:
  /// No file: every key is reported by its path alone.
  KeySources() = default;
  /// Records every key under `root` (maps and lists, a few levels deep) with its Source().
  explicit KeySources(const YamlNode& root);
  /// "file:line key 'a.b'" for a key that was in the file; "file key 'a.b' (default)" otherwise
  /// ("key 'a.b' (default)" without a file).
  std::string Of(const std::string& key_path) const;
  /// True if the file had `key_path`.
  bool Has(const std::string& key_path) const { return at_.count(key_path) > 0; }

 private:
  void Add(const YAML::Node& node, const std::string& path, int depth);
  std::string file_;
  std::map<std::string, std::string> at_;
};

/// The limits a plan works within and where its configuration's keys came from.
struct WorkBudget {
  WorkLimits limits;   ///< Defaults unless a flag raised them.
  KeySources sources;  ///< Set by the scene loader.
};

/// Throws Error at `key`'s source unless `predicted` (NaN and infinity never pass) is within the
/// limit of `kind`: one line with the predicted count, the limit and the flag that raises it.
void CheckWork(const WorkBudget& budget, WorkKind kind, double predicted, const std::string& key);
/// True if `predicted` is within the limit of `kind` (false for NaN and infinity).
bool WithinLimit(const WorkLimits& limits, WorkKind kind, double predicted);

/// One key that a predicted size depends on, with its value reset to the default.
template <typename Params>
struct SizeDriver {
  std::string key;                     ///< Key path in the scene file, e.g. "scan.speed".
  std::function<void(Params*)> reset;  ///< Sets the key's value back to its default.
};

/// The key among `drivers` that drives the size `predict(params)`: the first (drivers list rates,
/// speeds and steps before extents such as the region) whose reset to its default brings the
/// prediction within `limit`; if none does, the one whose reset shrinks it most (NaN counts as
/// infinite); if no reset shrinks it, `fallback` (the extent the size grows with, where the
/// caller knows one), else the first. Used to name the key in a refusal.
template <typename Params, typename Predict>
std::string DrivingKey(const Params& params,
                       const std::vector<SizeDriver<Params>>& drivers,
                       Predict predict,
                       double limit,
                       const std::string& fallback = "") {
  if (drivers.empty()) return fallback;
  auto finite = [](double x) { return x != x ? std::numeric_limits<double>::infinity() : x; };
  std::string best = fallback.empty() ? drivers.front().key : fallback;
  double best_size = finite(predict(params));  // a reset must shrink the size to count
  for (const auto& d : drivers) {
    Params p = params;
    d.reset(&p);
    const double size = finite(predict(p));
    if (size <= limit) return d.key;
    if (size < best_size) {
      best = d.key;
      best_size = size;
    }
  }
  return best;
}

}  // namespace povscan
