#pragma once
// The passes after stage 1 chosen by predicted cost, not by rule alone (issue #18 s.2). On the
// stage-1 model (the height map as a mesh) the planner predicts the coverage and time of a set of
// candidates:
//   - the paper's two-stage plan: stage 2's set cover (Borangiu et al. 2008, section 3);
//   - rasters along each candidate axis at pass overlaps 0.2, 0.4 and 0.6, each pass with its own
//     window of interest, frame rate and speed (planner/pass_window.h), as stage-2 passes have;
//   - mixtures: a raster, then stage-2 passes (the same predicted candidates, CoverFrom) only for
//     the cells the raster misses;
// and flies the cheapest that reaches the target coverage. Every candidate is scored against one
// reference set of cells (those stage 1 or any candidate reaches) and timed from where stage 1
// ended (passes and transits in their least-transit order). Stage 1's own cells count as covered
// for every candidate where its profile spacing is one the coverage tolerance allows; stage 1's
// time is the same for all (it has been flown) and is not part of the comparison.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "planner/adaptive.h"

namespace povscan::planner {

/// A pass vetting function: "" if the pass is accepted, else why not (reach, collision).
using PassCheck = std::function<std::string(const robot::PassSpec&)>;

/// One candidate for the passes after stage 1, predicted on the stage-1 model.
struct PlanCandidate {
  std::string name;      ///< "two_stage", "raster_x_o20" or "raster_x_o20+stage2".
  CoverPlan plan;        ///< Passes in flying order, covered cells (with the pre-covered ones) and
                         ///< predicted_time_s (passes and transits from the end of stage 1).
  int raster_passes{0};  ///< How many of the passes are a raster's (the rest are stage-2 passes).
  bool vetted{false};    ///< Its passes and their order have been checked by the vetting function.
  std::string refused;   ///< Why one of its passes is refused ("" if none is).
};

/// What ChoosePlan predicted and chose.
struct PlanChoiceResult {
  std::vector<PlanCandidate> candidates;  ///< The two-stage plan, rasters, then mixtures.
  int chosen{-1};                         ///< Index of the candidate to fly.
  int reference_cells{0};     ///< Cells stage 1 or any candidate reaches: coverage's denominator.
  int pre_covered_cells{0};   ///< Of those, the ones stage 1 already covers.
  double target_fraction{0};  ///< adaptive.target_fraction.
  /// The share of the reference cells that candidate i is predicted to cover.
  double Fraction(size_t i) const {
    return reference_cells ? double(candidates[i].plan.covered_cells) / reference_cells : 0;
  }
  /// Whether candidate i reaches the target share.
  bool Reaches(size_t i) const { return Fraction(i) >= target_fraction - 1e-12; }
  /// The candidate to fly.
  const PlanCandidate& Chosen() const { return candidates.at(chosen); }
};

/// The pass overlaps of the raster candidates.
constexpr double kRasterOverlaps[] = {0.2, 0.4, 0.6};

/// The scan parameters of the raster candidate along world axis `along` (0: x, 1: y) at
/// `overlap`: ctx's scan as a raster at table angle 0 (RasterCandidate and its size check).
robot::ScanParams RasterCandidateScan(const PlanningContext& ctx, int along, double overlap);

/// A raster along world axis `along` (0: x, 1: y) at `overlap` over ctx's region, at the scan's
/// standoff, speed and frame rate (robot::RasterPasses); each pass then as a stage-2 pass in its
/// own window on `model` (FitPassWindow). `cells` (if given) gets the cells they measure.
std::vector<robot::PassSpec> RasterCandidate(const RayCaster& model,
                                             const PlanningContext& ctx,
                                             int along,
                                             double overlap,
                                             std::vector<char>* cells = nullptr);

/// The cells of ctx.grid that `flown` passes measure on `model` where their profile spacing
/// (speed / frame rate) is at most the widest the coverage tolerance allows at their farthest
/// predicted depth (ToleranceSpacing): stage 1's points that count towards the final cloud.
std::vector<char> WellSpacedCells(const RayCaster& model,
                                  const PlanningContext& ctx,
                                  const std::vector<robot::PassSpec>& flown);

/// Predicts every candidate on `model` from `pre_covered` (one per grid cell, or empty) and the
/// probe pose `start`, and chooses the cheapest that reaches target_fraction of the reference
/// cells (if none does, the one covering most, then the cheapest). `accept` vets the stage-2
/// passes as the cover chooses them and the chosen candidate's raster passes before it is taken.
PlanChoiceResult ChoosePlan(const RayCaster& model,
                            const PlanningContext& ctx,
                            const std::vector<char>& pre_covered,
                            const PassCheck& accept,
                            const std::optional<RigidTransform>& start);

/// The same from candidates already predicted (PredictStage2Candidates on `model`).
PlanChoiceResult ChoosePlan(const RayCaster& model,
                            const PlanningContext& ctx,
                            const Stage2Candidates& cands,
                            const std::vector<char>& pre_covered,
                            const PassCheck& accept,
                            const std::optional<RigidTransform>& start);

}  // namespace povscan::planner
