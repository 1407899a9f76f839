#pragma once
// The paper's two-stage adaptive strategy (Borangiu et al. 2008, section 3), as planning steps
// that the pipeline runs with real renders in between:
//   stage 1: fast, coarse passes across the region, each placed by the next-pass rule (its
//            trapezoid's upper-left corner at the last point the previous pass detected); then
//            one supplementary pass per occluded area found in the stage-1 height map;
//   stage 2: slow, full-resolution passes chosen by a greedy set cover over the approximate model:
//            candidates vary the lateral offset, the height (standoff) and the tilt about the pass
//            direction, so that the trapezoid's sides clear the walls; each is scored by the cells
//            it is predicted to measure per second of scan time.
// Prediction ray-casts the model (the stage-1 height map as a mesh, or for `povscan plan` the
// scene's own geometry) with the laser fan, the trapezoid and the cameras' lines of sight.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/probe.h"
#include "core/ray_caster.h"
#include "core/yaml_reader.h"
#include "planner/coverage.h"
#include "planner/fov_model.h"
#include "planner/height_map.h"
#include "planner/profile_mesh.h"
#include "robot/scan_path.h"

namespace povscan::planner {

/// Which way stage 1's passes run.
enum class Stage1Direction {
  kAuto,  ///< Along the region's longer side, for fewer passes and turns.
  kScan,  ///< Along scan.pass_direction.
  kX,     ///< Along world x.
  kY,     ///< Along world y.
};
/// Names: auto, scan, x, y.
const EnumNames<Stage1Direction>& Stage1DirectionNames();

/// Which pass directions stage-2 and supplementary candidates may take.
enum class Stage2Directions {
  kBoth,  ///< Along x and along y.
  kScan,  ///< Only along scan.pass_direction.
};
/// Names: both, scan.
const EnumNames<Stage2Directions>& Stage2DirectionsNames();

/// How an adaptive stage-2 pass sets its frame rate and speed (planner/pass_window.h).
enum class PassTiming {
  kWindow,  ///< The highest rate its own window of interest allows, at the same spacing.
  kFixed,   ///< stage2_speed and stage2_frame_rate, slowed where the window cannot keep them.
};
/// Names: window, fixed.
const EnumNames<PassTiming>& PassTimingNames();

/// How the passes after stage 1 are chosen (planner/plan_choice.h; issue #18 s.2).
enum class PlanChoice {
  kCost,      ///< The cheapest predicted candidate reaching the target: two-stage, raster, mixture.
  kTwoStage,  ///< Always the paper's stage-2 set cover.
};
/// Names: cost, two_stage.
const EnumNames<PlanChoice>& PlanChoiceNames();

/// `adaptive:` in a scene file.
struct AdaptiveParams {
  double stage1_speed_mm_s{150};    ///< Stage 1 flies fast...
  double stage1_frame_rate_hz{50};  ///< ...at a low frame rate (3 mm between profiles)...
  double stage1_standoff_mm{0};     ///< ...and high (wide, coarse lines); 0: the highest that
                                    ///< keeps the region's depth span in the probe's range.
  double stage2_speed_mm_s{0};      ///< 0: the scan's speed.
  double stage2_frame_rate_hz{0};   ///< 0: the scan's frame rate.
  double cell_mm{1};                ///< Planning grid cell (stage 2's targets).
  double max_tilt_deg{30};          ///< Stage-2 tilts about the pass direction, +-this...
  double tilt_step_deg{10};         ///< ...in these steps.
  std::vector<double> standoffs;    ///< Stage-2 heights to try (empty: the scan's standoff, the
                                    ///< stage-1 standoff, half-way between, and 5 mm inside the
                                    ///< far range: the widest line on the part's top).
  double offset_step_mm{5};         ///< Stage-2 lateral offsets, this far apart.
  double target_fraction{0.995};    ///< Stop when this share of the coverable cells is covered.
  double redundancy_cell_mm{0.2};   ///< Merged cloud: one point per cube of this size.
  int min_hole_cells{2};            ///< Smaller unmeasured areas are not occlusions.
  double transit_overhead_s{0.5};   ///< Per pass, for the set cover's cost.
  double window_margin_mm{8};       ///< A pass's window: its predicted depths +- this much.
  int repair_rounds{0};             ///< After stage 2, rounds of passes over the cells still
                                    ///< unmeasured (beyond the paper; 0: none).
  PassTiming pass_timing{PassTiming::kWindow};  ///< Stage 2's frame rate and speed per pass.
  /// Stage 1's passes run along x, y, scan (scan.pass_direction) or auto: the region's longer
  /// side, for fewer passes and turns.
  Stage1Direction stage1_direction{Stage1Direction::kAuto};
  /// Stage-2 and supplementary candidates: both pass directions, or only the scan's.
  Stage2Directions stage2_directions{Stage2Directions::kBoth};
  /// After stage 1: the cheapest candidate predicted to reach target_fraction (cost), or always
  /// the paper's two-stage plan (two_stage).
  PlanChoice plan_choice{PlanChoice::kCost};
  /// What stage 2 (and the plan choice) plans on: the mesh of stage 1's profiles in front of a
  /// lowered height map (profile_mesh), or the stage-1 height map alone (height_map, the paper's
  /// grid and the default before 2026-12-24); planner/profile_mesh.h.
  Stage2Model stage2_model{Stage2Model::kProfileMesh};
};

/// Loads `adaptive:` (unknown keys are errors).
AdaptiveParams LoadAdaptiveParams(const YamlNode& node);

/// The geometry every planning step shares.
struct PlanningContext {
  const Probe* probe{nullptr};
  FovTrapezoid fov;
  robot::ScanParams scan;  ///< Region, pass direction, speeds, standoff.
  AdaptiveParams params;
  Grid grid;        ///< Over the scan region.
  double z_top{0};  ///< Highest surface in the region (the part's known bounding box).
  double z_low{0};  ///< Lowest surface in the region.
  double max_incidence_deg{80};
  double tolerance_mm{0.3};  ///< coverage.tolerance_mm: bounds stage 2's profile spacing.
};

/// The stage-1 height map's grid: `cell_mm` across the passes, and along them at least the
/// stage-1 distance between profiles (so that the gaps between coarse profiles are not holes).
Grid Stage1Grid(const PlanningContext& ctx);

/// The world axis (0: x, 1: y) the passes run along, from `scan.pass_direction`.
int AlongAxis(const PlanningContext& ctx);
/// The unit vector across the passes (the axis stage 1 advances along).
Eigen::Vector3d AcrossUnit(const PlanningContext& ctx);

/// The same context with the passes along world axis `along` (0: x, 1: y).
PlanningContext WithPassAxis(const PlanningContext& ctx, int along);
/// The axis stage 1's passes run along (`stage1_direction`).
int Stage1Axis(const PlanningContext& ctx);
/// The axes stage-2 and supplementary candidates run along (`stage2_directions`).
std::vector<int> CandidateAxes(const PlanningContext& ctx);

/// Builds the context for `scan` over its region; `tolerance_mm` is coverage.tolerance_mm.
PlanningContext MakeContext(const Probe& probe,
                            const robot::ScanParams& scan,
                            const AdaptiveParams& params,
                            double z_top,
                            double z_low,
                            double tolerance_mm = 0.3);

/// A pass aimed at `aim` (across-axis coordinate on the surface at z_top) from `standoff_mm`,
/// leaning `lean_deg` about the pass direction (positive: the laser comes from the -across side),
/// running along the pass axis over the region, forwards or the other way (robot::Reversed: turned
/// round or travelling backwards, as `scan.turn_round` says).
robot::PassSpec AimedPass(const PlanningContext& ctx,
                          double aim,
                          double standoff_mm,
                          double lean_deg,
                          bool forward,
                          double speed_mm_s,
                          double frame_rate_hz,
                          int stage);

/// What a pass is predicted to measure on `model`: grid cells, and the farthest point along the
/// across axis.
struct Prediction {
  std::vector<int> cells;     ///< Sorted, unique.
  double max_across{-1e300};  ///< Largest across-axis coordinate of a measured point.
  double depth_min{1e300}, depth_max{-1e300};  ///< Depth range along z_P of the measured points.
  std::vector<Eigen::Vector3d> points;         ///< The measured points themselves (if asked for).
  std::vector<Eigen::Vector2i> point_at;       ///< With points: each one's (pose, fan ray) index.
};

/// As PredictPass, for arbitrary probe poses (a spiral's frames, say).
Prediction PredictPoses(const RayCaster& model,
                        const PlanningContext& ctx,
                        const std::vector<RigidTransform>& poses,
                        int rays = 0,
                        bool keep_points = false);

/// The probe poses PredictPass casts from: one every grid cell along the pass, both ends included.
std::vector<RigidTransform> PassPoses(const PlanningContext& ctx, const robot::PassSpec& pass);

/// Casts the laser fan every grid cell along the pass (`rays` rays across the part of the fan the
/// trapezoid can hold; 0: enough for hits less than a cell apart); a hit counts if it is inside
/// the trapezoid, not too grazing, and a camera sees it.
Prediction PredictPass(const RayCaster& model,
                       const PlanningContext& ctx,
                       const robot::PassSpec& pass,
                       int rays = 0,
                       bool keep_points = false);

/// Stage 1's first pass (its upper-left corner at the region's start) and the following ones by
/// the next-pass rule from the last detected across coordinate; nullopt once the region is done.
/// The trapezoid is cut at the part's top (the stage-1 standoff): its corner there is the one
/// that bounds the data. Passes run along ctx's pass axis.
std::optional<robot::PassSpec> Stage1Pass(const PlanningContext& ctx,
                                          int index,
                                          std::optional<double> last_detected,
                                          double previous_centre);

/// The supplementary pass that best covers `hole` (cells of `hole_grid`) on `model`; nullopt if
/// no candidate reaches it. Stage 1: at stage 1's standoff, speed and rate; otherwise (a repair
/// pass after stage 2) at the scan's standoff and stage 2's speed and rate, each candidate in its
/// own window (FitPassWindow).
std::optional<robot::PassSpec> SupplementaryPass(const RayCaster& model,
                                                 const PlanningContext& ctx,
                                                 const Hole& hole,
                                                 const Grid& hole_grid,
                                                 int stage = 1);

/// Stage 1's supplementary passes for `holes`: each hole's SupplementaryPass (if `accept`, a
/// reach and collision check, takes it), then, while it saves time, two passes replaced by one
/// lengthened over both stretches if it measures at least 90 % of what each hole's own pass did.
/// `stage` as SupplementaryPass's.
std::vector<robot::PassSpec> SupplementaryPasses(
    const RayCaster& model,
    const PlanningContext& ctx,
    const std::vector<Hole>& holes,
    const Grid& hole_grid,
    const std::function<std::string(const robot::PassSpec&)>& accept,
    int stage = 1);

/// The cells of `ctx.grid` whose centres fall in `hole`'s cells of `hole_grid`.
std::vector<char> HoleMask(const PlanningContext& ctx, const Hole& hole, const Grid& hole_grid);

/// Stage 2's chosen passes and their predicted cover.
struct CoverPlan {
  std::vector<robot::PassSpec> passes;  ///< In scan order.
  int target_cells{0};                  ///< Cells of the region on the model's surface.
  int coverable_cells{0};               ///< Those some candidate reaches.
  int covered_cells{0};                 ///< Those the chosen passes reach.
  int candidates{0};                    ///< Candidates evaluated.
  int rejected{0};                      ///< Chosen but refused by `accept` (reach, collision).
  int pruned{0};         ///< Chosen, then dropped: the others cover enough without them.
  int improved_from{0};  ///< Passes of the greedy cover that a cheaper exhaustive one replaced.
  std::vector<std::string> rejections;  ///< Why, for the report.
  double predicted_time_s{0};           ///< The passes and the transits between them, as ordered.
  /// covered / coverable.
  double PredictedFraction() const {
    return coverable_cells ? static_cast<double>(covered_cells) / coverable_cells : 0;
  }
};

/// Stage 2's candidate passes and what each is predicted to measure on the model.
struct Stage2Candidates {
  std::vector<robot::PassSpec> passes;  ///< Each at the rate and speed of its own window.
  std::vector<Prediction> predictions;  ///< predictions[i]: what passes[i] measures.
};

/// Stage 2's candidates (offsets, standoffs and tilts along CandidateAxes) predicted on `model`,
/// each fitted to its own window (FitPassWindow); sizes are checked first (CheckStage2Size).
Stage2Candidates PredictStage2Candidates(const RayCaster& model, const PlanningContext& ctx);

/// PlanStage2's set cover over `cands`, the cells `pre_covered` marks (one per grid cell; empty:
/// none) counting as covered already and as coverable: a mixture's stage 2 covers only what its
/// raster misses (issue #18 s.2). Its counts include the pre-covered cells.
CoverPlan CoverFrom(const PlanningContext& ctx,
                    const Stage2Candidates& cands,
                    const std::vector<char>& pre_covered,
                    const std::function<std::string(const robot::PassSpec&)>& accept,
                    const std::optional<RigidTransform>& start = std::nullopt);

/// Stage 2 of the paper's strategy: PredictStage2Candidates, then CoverFrom with nothing
/// pre-covered. The cover is greedy (the pass with the most newly covered cells per second) until
/// `target_fraction` of the coverable cells are covered; then a reverse delete drops chosen passes
/// (dearest first) that the others make unnecessary, and an exhaustive search of all single
/// passes, pairs and (with three or more chosen) triples of the largest candidates replaces the
/// cover with one that covers as many cells in less time (passes plus the transits of their best
/// order from `start`), where there is one. `accept` vets each chosen pass (returns an empty
/// string or the reason it is refused). Passes are then ordered by OrderPasses from `start`.
/// Candidates run along CandidateAxes.
CoverPlan PlanStage2(const RayCaster& model,
                     const PlanningContext& ctx,
                     const std::function<std::string(const robot::PassSpec&)>& accept,
                     const std::optional<RigidTransform>& start = std::nullopt);

/// The transit time through `passes` in the given order (from `start` if given): the robot's
/// rest-to-rest moves between one pass's end and the next one's start.
double TransitTime(const std::vector<robot::PassSpec>& passes,
                   const robot::MotionLimits& limits,
                   const std::optional<RigidTransform>& start = std::nullopt);

/// The time to fly `passes` in the given order from `start` (if given): each pass's rest-to-rest
/// trapezoid and the transits between them (TransitTime); what the set cover weighs.
double PassesTime(const std::vector<robot::PassSpec>& passes,
                  const robot::MotionLimits& limits,
                  const std::optional<RigidTransform>& start = std::nullopt);

/// The order and direction of travel of `passes` with the least transit time (a pass may run the
/// other way, robot::Reversed with `turn_round`, if `accept` allows it), starting from the probe
/// pose `start` if given. Exact (dynamic programming over subsets) up to 12 passes, nearest
/// neighbour beyond.
std::vector<robot::PassSpec> OrderPasses(
    const std::vector<robot::PassSpec>& passes,
    const robot::MotionLimits& limits,
    bool turn_round,
    const std::function<std::string(const robot::PassSpec&)>& accept,
    const std::optional<RigidTransform>& start = std::nullopt);

/// The predicted share of the grid's surface cells (those the model has) that the predictions
/// cover together; only of the cells `scannable` marks, if given (ScannableCells).
double PredictedCoverage(const RayCaster& model,
                         const PlanningContext& ctx,
                         const std::vector<Prediction>& predictions,
                         const std::vector<char>* scannable = nullptr);

/// One sample per surface cell of ctx.grid (its centre's vertical ray on `model`): covered if a
/// prediction measures the cell, scannable as `scannable` marks it (every cell if null); for
/// PredictedCoverage, or a map of them (planner/coverage.h CoverageMapPng).
std::vector<SurfaceSample> PredictedSamples(const RayCaster& model,
                                            const PlanningContext& ctx,
                                            const std::vector<Prediction>& predictions,
                                            const std::vector<char>* scannable = nullptr);

/// The cells of ctx.grid whose centres some admissible pose could measure on `truth`
/// (SampleScannableSurface's test with `coverage`'s tilts and incidence, one sample per cell):
/// 1 scannable, 0 not.
std::vector<char> ScannableCells(const RayCaster& truth,
                                 const PlanningContext& ctx,
                                 const CoverageParams& coverage);

/// Predictions of many passes at once (on every core).
std::vector<Prediction> PredictAll(const RayCaster& model,
                                   const PlanningContext& ctx,
                                   const std::vector<robot::PassSpec>& passes);

}  // namespace povscan::planner
