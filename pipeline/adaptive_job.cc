#include "pipeline/adaptive_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "cloud/ply_io.h"
#include "cloud/scan_files.h"
#include "core/error.h"
#include "image_proc/image_file.h"
#include "pipeline/files.h"
#include "pipeline/html_report.h"
#include "pipeline/scan_report.h"
#include "pipeline/work_checks.h"
#include "planner/adaptive_size.h"
#include "planner/coverage.h"
#include "planner/height_map.h"
#include "planner/plan_choice.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

std::string PassName(const char* stage, int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s_%02d", stage, i);
  return buf;
}

robot::ScanPlan PlanOf(const SceneConfig& c, const std::vector<robot::PassSpec>& passes) {
  return robot::PlanPasses(passes, robot::LimitsOf(c.scan, c.table), c.table, c.scan.budget);
}

// The reach, joint-limit, singularity and collision checks of a plan: "" or why it is refused
// (the verdict only: the distance is measured where the margin could fail).
std::string Vet(const SceneConfig& c, const robot::ScanPlan& plan) {
  try {
    VetPlan(c, plan, robot::ClearanceQuery::kWhereMarginCouldFail);
    return "";
  } catch (const Error& e) {
    return e.what();
  }
}

// What one pass gave: its points (frames numbered within the pass) and frame poses in T.
struct PassData {
  cloud::PointCloud cloud;
  std::vector<RigidTransform> poses_T;
  int frames{0};
};

// Scans one pass: for real (render + reconstruct) or by prediction on the exact geometry.
using PassScanner = std::function<PassData(
    const std::string& name, const robot::PassSpec& pass, const SensorWindow& window)>;

struct AdaptiveRun {
  std::vector<PassRecord> records;
  std::vector<PassData> data;
  planner::CoverPlan stage2;                        ///< The passes flown after stage 1.
  std::optional<planner::PlanChoiceResult> choice;  ///< With plan_choice: cost.
  int holes{0}, stage1{0}, supplementary{0};
  planner::HeightMap stage1_map;
  robot::ScanPlan combined;
  double stage1_end_s{0};          ///< Time of the last stage-1 frame in the combined motion.
  std::vector<std::string> notes;  ///< ScanNotes: what the configuration cannot deliver.
};

// The 12 largest of `holes`, largest first: each gets a supplementary pass.
void KeepLargest(std::vector<planner::Hole>* holes) {
  std::sort(holes->begin(), holes->end(), [](const auto& a, const auto& b) {
    return a.cells.size() > b.cells.size();
  });
  if (holes->size() > 12) holes->resize(12);
}

// The two stages in order, each pass scanned (for real or by prediction) before the next one is
// placed: stage 1 by the next-pass rule, a supplementary pass per occlusion, then stage 2's cover.
class StageRunner {
 public:
  StageRunner(const SceneConfig& c, const RayCaster& truth, PassScanner scan_pass, bool progress)
      : c_(c), scan_pass_(std::move(scan_pass)), progress_(progress) {
    // The planner's passes all run at table angle 0; other angles would be silently ignored.
    POVSCAN_THROW_UNLESS(c.scan.table_angles.size() == 1 && c.scan.table_angles[0] == 0,
                         Str(c.file.string(), " key 'scan.table_angles'"),
                         "the adaptive strategy plans at table angle 0 only; remove table_angles "
                         "or scan with pattern raster or spiral");
    const auto heights = RegionHeights(c, truth);
    z_top_ = heights[0];
    z_low_ = heights[1];
    ctx_ =
        planner::MakeContext(c.probe, c.scan, c.adaptive, z_top_, z_low_, c.coverage.tolerance_mm);
    planner::CheckAdaptiveSize(ctx_);  // both stages' grids, passes, candidates, before stage 1
    ctx1_ = planner::WithPassAxis(ctx_, planner::Stage1Axis(ctx_));
    run_.notes = ScanNotes(c, z_top_, z_low_);
    if (progress_)
      for (const auto& note : run_.notes) std::cerr << "note: " << note << "\n";
  }

  AdaptiveRun Run() {
    Stage1();
    Supplementary();
    Stage2();
    for (int round = 0; round < c_.adaptive.repair_rounds && Repair(round); ++round) {
    }
    return std::move(run_);
  }

 private:
  // The reach, limit, singularity and collision checks of one pass on its own.
  std::string Accept(const robot::PassSpec& p) const { return Vet(c_, PlanOf(c_, {p})); }

  void Scan(const std::string& name, const robot::PassSpec& p, const planner::PassWindow& pw) {
    const SensorWindow& w = pw.window;
    PassData d = scan_pass_(name, p, w);
    if (name.rfind("stage1/", 0) == 0)
      stage1_.insert(stage1_.end(), d.cloud.begin(), d.cloud.end());
    PassRecord r;
    r.name = name;
    r.spec = p;
    r.frames = d.frames;
    r.points = d.cloud.size();
    r.predicted_depth_min = w.depth_near_mm;
    r.predicted_depth_max = w.depth_far_mm;
    r.window = pw;
    if (progress_)
      std::cerr << "adaptive: " << name << ": " << r.frames << " frames, " << r.points
                << " points\n";
    run_.records.push_back(r);
    run_.data.push_back(std::move(d));
  }

  // Stage 1: coarse passes by the next-pass rule, each placed from the previous one's data.
  void Stage1() {
    const double s1 = ctx_.params.stage1_standoff_mm;

    std::optional<double> last;
    double prev = 0;
    for (int i = 0;; ++i) {
      auto p = planner::Stage1Pass(ctx1_, i, last, prev);
      if (!p) break;
      const std::string why = Accept(*p);
      POVSCAN_THROW_UNLESS(why.empty(), Str("stage-1 pass ", i), "refused: ", why);
      // The region's whole depth span (1 mm spare): stage 1 knows no more of the part.
      const planner::PassWindow w1 =
          planner::FitPassWindow(ctx_, s1 - 1, s1 + (z_top_ - z_low_) + 1, &*p);
      Scan(Str("stage1/", PassName("pass", i)), *p, w1);
      last.reset();
      for (const auto& q : run_.data.back().cloud)
        last = std::max(last.value_or(-1e300), q.p_W.dot(planner::AcrossUnit(ctx1_)));
      prev = p->a[1 - planner::AlongAxis(ctx1_)];
      ++run_.stage1;
      POVSCAN_THROW_UNLESS(i < 200, "stage 1", "more than 200 passes; the region is too wide");
    }
  }

  // Occlusions: unmeasured areas of the stage-1 height map, one supplementary pass each (merged
  // where one serves two), flown in the order and directions with the least transit time.
  void Supplementary() {
    const planner::Grid g1 = planner::Stage1Grid(ctx1_);
    const planner::HeightMap map = planner::BuildHeightMap(stage1_, g1);
    auto holes = planner::FindHoles(map, c_.adaptive.min_hole_cells);
    run_.holes = static_cast<int>(holes.size());
    KeepLargest(&holes);  // stage 2 covers what remains
    const RayCaster model(Workpiece{0.6, {map.ToMesh(FloorZ())}, {}});
    auto accept = [&](const robot::PassSpec& p) { return Accept(p); };
    std::vector<robot::PassSpec> supp =
        planner::SupplementaryPasses(model, ctx1_, holes, g1, accept);
    supp = planner::OrderPasses(supp,
                                robot::LimitsOf(c_.scan, c_.table),
                                c_.scan.turn_round,
                                accept,
                                robot::PassPose(run_.records.back().spec, true));
    for (size_t k = 0; k < supp.size(); ++k) {
      const planner::PassWindow w =
          planner::FitPassWindow(ctx_, planner::PredictPass(model, ctx_, supp[k]), &supp[k]);
      Scan(Str("stage1/", PassName("supp", static_cast<int>(k))), supp[k], w);
    }
    run_.supplementary = static_cast<int>(supp.size());
    run_.stage1_map = planner::BuildHeightMap(stage1_, g1);
  }

  // Stage 2: the set cover on the approximate model; the whole motion, transits and table turns
  // included, is checked once more before any stage-2 pass renders.
  void Stage2() {
    const RayCaster model(Stage2Part());
    auto accept = [&](const robot::PassSpec& p) { return Accept(p); };
    const RigidTransform start = robot::PassPose(run_.records.back().spec, true);
    if (c_.adaptive.plan_choice == planner::PlanChoice::kTwoStage) {
      run_.stage2 = planner::PlanStage2(model, ctx_, accept, start);
    } else {
      std::vector<robot::PassSpec> flown;
      for (const auto& r : run_.records) flown.push_back(r.spec);
      run_.choice = planner::ChoosePlan(
          model, ctx_, planner::WellSpacedCells(model, ctx_, flown), accept, start);
      run_.stage2 = run_.choice->Chosen().plan;
      if (progress_) std::cerr << "adaptive: plan " << run_.choice->Chosen().name << "\n";
    }
    std::vector<robot::PassSpec> s2 = run_.stage2.passes;
    std::vector<planner::PassWindow> w2;
    for (auto& p : s2)
      w2.push_back(planner::FitPassWindow(ctx_, planner::PredictPass(model, ctx_, p), &p));
    std::vector<robot::PassSpec> all;
    for (const auto& r : run_.records) all.push_back(r.spec);
    all.insert(all.end(), s2.begin(), s2.end());
    planner::CheckPassesSize(ctx_, all, c_.table);
    run_.combined = PlanOf(c_, all);
    for (const auto& f : run_.combined.frames)
      if (f.pass < static_cast<int>(run_.records.size()))
        run_.stage1_end_s = std::max(run_.stage1_end_s, f.time_s);
    const std::string why = Vet(c_, run_.combined);
    POVSCAN_THROW_UNLESS(why.empty(), "adaptive plan", "the combined motion is refused: ", why);
    for (size_t i = 0; i < s2.size(); ++i)
      Scan(Str("stage2/", PassName("pass", static_cast<int>(i))), s2[i], w2[i]);
  }

  // A repair round (adaptive.repair_rounds, beyond the paper): the cells of the planning grid
  // that no pass has measured yet, on the model of every point so far, each area given a pass as
  // stage 1's occlusions are, at stage 2's resolution. False once there is nothing to repair.
  bool Repair(int round) {
    cloud::PointCloud all;
    for (const auto& d : run_.data) all.insert(all.end(), d.cloud.begin(), d.cloud.end());
    const planner::HeightMap map = planner::BuildHeightMap(all, ctx_.grid);
    auto holes = planner::FindHoles(map, c_.adaptive.min_hole_cells);
    KeepLargest(&holes);  // the next round takes the rest
    if (holes.empty()) return false;
    const RayCaster model(Workpiece{0.6, {map.ToMesh(FloorZ())}, {}});
    auto accept = [&](const robot::PassSpec& p) { return Accept(p); };
    std::vector<robot::PassSpec> passes =
        planner::SupplementaryPasses(model, ctx_, holes, ctx_.grid, accept, 2);
    passes = planner::OrderPasses(passes,
                                  robot::LimitsOf(c_.scan, c_.table),
                                  c_.scan.turn_round,
                                  accept,
                                  robot::PassPose(run_.records.back().spec, true));
    if (passes.empty()) return false;
    std::vector<robot::PassSpec> all_passes;
    for (const auto& r : run_.records) all_passes.push_back(r.spec);
    all_passes.insert(all_passes.end(), passes.begin(), passes.end());
    planner::CheckPassesSize(ctx_, all_passes, c_.table);
    run_.combined = PlanOf(c_, all_passes);
    const std::string why = Vet(c_, run_.combined);
    POVSCAN_THROW_UNLESS(why.empty(), "adaptive plan", "the repair passes are refused: ", why);
    for (size_t k = 0; k < passes.size(); ++k) {
      const planner::PassWindow w =
          planner::FitPassWindow(ctx_, planner::PredictPass(model, ctx_, passes[k]), &passes[k]);
      Scan(Str("stage2/", PassName(Str("repair", round).c_str(), static_cast<int>(k))),
           passes[k],
           w);
    }
    return true;
  }

  double FloorZ() const { return z_low_ - 20; }

  // The part as stage 2 plans on it (adaptive.stage2_model), from stage 1's passes.
  Workpiece Stage2Part() const {
    std::vector<planner::ProfilePass> passes;
    for (const auto& d : run_.data) {
      planner::ProfilePass p{&d.cloud, {}};
      for (const auto& X : d.poses_T) p.origins.push_back(X.translation());
      passes.push_back(std::move(p));
    }
    return planner::Stage2Workpiece(c_.adaptive.stage2_model,
                                    run_.stage1_map,
                                    stage1_,
                                    passes,
                                    planner::ProfileViewLimitDeg(ctx_.max_incidence_deg),
                                    FloorZ());
  }

  const SceneConfig& c_;
  PassScanner scan_pass_;
  bool progress_;
  double z_top_{0}, z_low_{0};
  planner::PlanningContext ctx_, ctx1_;
  cloud::PointCloud stage1_;  ///< Stage 1's points, supplementary passes included.
  AdaptiveRun run_;
};

AdaptiveRun RunStages(const SceneConfig& c,
                      const RayCaster& truth,
                      const PassScanner& scan_pass,
                      bool progress) {
  return StageRunner(c, truth, scan_pass, progress).Run();
}

// A pass's window of interest, the rate it allows and the spacing the coverage tolerance allows.
Json WindowJson(const planner::PassWindow& w) {
  Json rows = Json::array();
  for (const auto& r : w.window.rows) rows.push_back({r[0], r[1]});
  return {{"depth_near_mm", w.window.depth_near_mm},
          {"depth_far_mm", w.window.depth_far_mm},
          {"rows", rows},
          {"max_rows", w.window.max_rows},
          {"max_frame_rate_hz", w.window.max_frame_rate_hz},
          {"tolerance_spacing_mm", w.tolerance_spacing_mm}};
}

Json PassJson(const PassRecord& r) {
  return {{"name", r.name},
          {"stage", r.spec.stage},
          {"start", {r.spec.a.x(), r.spec.a.y()}},
          {"end", {r.spec.b.x(), r.spec.b.y()}},
          {"z_mm", r.spec.z_mm},
          {"tilt_deg", r.spec.tilt_deg},
          {"facing_back", r.spec.facing_back},
          {"table_deg", r.spec.table_deg},
          {"speed_mm_s", r.spec.speed_mm_s},
          {"frame_rate_hz", r.spec.frame_rate_hz},
          {"spacing_mm", r.spec.speed_mm_s / r.spec.frame_rate_hz},
          {"window", WindowJson(r.window)},
          {"frames", r.frames},
          {"points", r.points}};
}

void WritePlanYaml(robot::ScanPattern strategy,
                   const std::vector<PassRecord>& passes,
                   const robot::ScanPlan& plan,
                   const fs::path& file) {
  std::ostringstream os;
  os << std::setprecision(10) << "# povscan plan: the passes in scan order (laser origin start and"
     << " end, world mm; tilt about the pass direction)\nstrategy: "
     << NameOf(robot::ScanPatternNames(), strategy) << "\npath_length_mm: " << plan.path_length_mm
     << "\nscan_time_s: " << plan.scan_time_s << "\nframes: " << plan.frames.size()
     << "\npasses:\n";
  for (const auto& r : passes)
    os << "  - { name: " << r.name << ", stage: " << r.spec.stage << ", start: [" << r.spec.a.x()
       << ", " << r.spec.a.y() << "], end: [" << r.spec.b.x() << ", " << r.spec.b.y()
       << "], z: " << r.spec.z_mm << ", tilt_deg: " << r.spec.tilt_deg
       << ", facing_back: " << (r.spec.facing_back ? "true" : "false")
       << ", table_deg: " << r.spec.table_deg << ", speed: " << r.spec.speed_mm_s
       << ", frame_rate: " << r.spec.frame_rate_hz << " }\n";
  if (passes.empty()) os << "  []  # one continuous path (spiral); see frames\n";
  WriteText(file, os.str());
}

// Scans each pass for real: its own folder, streamed through RunPlannedScan, its cloud kept in
// memory for the planner.
PassScanner RealPasses(const SceneConfig& c,
                       const fs::path& dir,
                       const ScanOptions& opt,
                       AdaptiveSummary* s) {
  return
      [&c, dir, opt, s](const std::string& name, const robot::PassSpec& p, const SensorWindow& w) {
        ScanOptions po = opt;
        po.progress = false;
        po.coverage = false;
        po.max_frames.reset();
        po.sync_tcp = false;
        po.html_report = false;  // the adaptive scan's own report covers its passes
        CloudCollector collector;
        po.observers.push_back(&collector);
        const ScanSummary r = RunPlannedScan(c, PlanOf(c, {p}), w, dir / name, po, name);
        s->render_seconds += r.render.stats.wall_s;
        s->reconstruct_seconds += r.reconstruct.reconstruct_seconds;
        PassData d;
        d.cloud = collector.cloud();
        d.frames = r.render.frames;
        d.poses_T = collector.poses();
        if (opt.progress)
          std::cerr << "adaptive: " << name << ": rendered " << r.render.stats.rendered
                    << ", reused " << r.render.stats.reused << "\n";
        return d;
      };
}

// Every pass's points in one cloud, frames renumbered across passes; their laser origins.
struct MergedPasses {
  cloud::PointCloud cloud;
  std::vector<RigidTransform> poses;
  std::vector<Vector3d> origins;
};

MergedPasses Merge(const std::vector<PassData>& passes) {
  MergedPasses m;
  for (const auto& d : passes) {
    const uint32_t base = static_cast<uint32_t>(m.poses.size());
    for (auto q : d.cloud) {
      q.frame += base;
      m.cloud.push_back(q);
    }
    for (const auto& X : d.poses_T) {
      m.poses.push_back(X);
      m.origins.push_back(X.translation());
    }
  }
  return m;
}

// The laser origin of every frame of the merged cloud, with its pass's index.
std::vector<std::array<float, 4>> MergedPath(const AdaptiveRun& run) {
  std::vector<std::array<float, 4>> path;
  for (size_t k = 0; k < run.data.size(); ++k)
    for (const auto& X : run.data[k].poses_T) {
      const Vector3d p = X.translation();
      path.push_back({float(p.x()), float(p.y()), float(p.z()), float(k)});
    }
  return path;
}

std::vector<std::string> PassNames(const std::vector<PassRecord>& records) {
  std::vector<std::string> names;
  for (const auto& r : records) names.push_back(r.name);
  return names;
}

// The given-against-used record of an adaptive scan: the frame cap and the latching chain apply
// to planned paths, not to passes planned from the scan's own data.
std::vector<SettingUse> AdaptiveSettings(const ScanOptions& opt) {
  std::vector<SettingUse> u;
  if (opt.max_frames)
    u.push_back({"max_frames",
                 Str(*opt.max_frames),
                 "0",
                 "an adaptive scan's passes are planned from its own stage-1 data; every frame of "
                 "them is scanned"});
  if (opt.sync_tcp)
    u.push_back({"poses",
                 "latched",
                 "planned",
                 "the latching chain runs along planned paths (raster, spiral); adaptive passes "
                 "use the planned poses"});
  return u;
}

Json StagesJson(const std::vector<PassRecord>& records) {
  Json stages = Json::array();
  auto stage = [&](const char* name, const std::string& prefix) {
    int n = 0, frames = 0;
    size_t points = 0;
    for (const auto& r : records)
      if (r.name.rfind(prefix, 0) == 0) {
        ++n;
        frames += r.frames;
        points += r.points;
      }
    stages.push_back({{"stage", name}, {"passes", n}, {"frames", frames}, {"points", points}});
  };
  stage("1", "stage1/pass");
  stage("1-supplementary", "stage1/supp");
  stage("2", "stage2/");
  return stages;
}

Json CoverJson(const planner::CoverPlan& p) {
  return {{"candidates", p.candidates},
          {"coverable_cells", p.coverable_cells},
          {"covered_cells", p.covered_cells},
          {"predicted_fraction", p.PredictedFraction()},
          {"rejected", p.rejected},
          {"pruned", p.pruned},
          {"improved_from", p.improved_from},
          {"rejections", p.rejections}};
}

// The candidates ChoosePlan predicted after stage 1 and the one chosen; stage 1's time
// (`stage1_end_s`, flown by every candidate) comes on top of each one's.
Json ChoiceJson(const std::optional<planner::PlanChoiceResult>& choice, double stage1_end_s) {
  if (!choice) return {{"mode", "two_stage"}};
  const planner::PlanChoiceResult& r = *choice;
  Json cands = Json::array();
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const planner::PlanCandidate& k = r.candidates[i];
    cands.push_back({{"name", k.name},
                     {"passes", k.plan.passes.size()},
                     {"raster_passes", k.raster_passes},
                     {"predicted_coverage", r.Fraction(i)},
                     {"reaches_target", r.Reaches(i)},
                     {"predicted_time_after_stage1_s", k.plan.predicted_time_s},
                     {"predicted_total_s", stage1_end_s + k.plan.predicted_time_s},
                     {"refused", k.refused}});
  }
  return {{"mode", "cost"},
          {"chosen", r.Chosen().name},
          {"target_fraction", r.target_fraction},
          {"reference_cells", r.reference_cells},
          {"pre_covered_cells", r.pre_covered_cells},
          {"stage1_end_s", stage1_end_s},
          {"candidates", cands}};
}

Json AdaptiveReport(const SceneConfig& c,
                    const AdaptiveSummary& s,
                    const AdaptiveRun& run,
                    const std::vector<SettingUse>& settings,
                    bool ground_truth) {
  Json report;
  report["config"] = c.file.string();
  report["strategy"] = "adaptive";
  report["settings"] = SettingsJson(settings);
  report["frames"] = s.frames;
  report["points"] = s.points;
  report["points_merged"] = s.points_merged;
  report["redundant_removed"] = s.redundant_removed;
  report["redundancy_cell_mm"] = c.adaptive.redundancy_cell_mm;
  report["free_space"] = FreeSpaceJson(s.free_space);
  report["path_length_mm"] = s.path_length_mm;
  report["scan_time_s"] = s.scan_time_s;
  report["stage1_end_s"] = run.stage1_end_s;
  report["render_seconds"] = s.render_seconds;
  report["reconstruct_seconds"] = s.reconstruct_seconds;
  if (ground_truth) {
    report["coverage"] = CoverageJson(s.coverage, c.coverage);
    report["ground_truth"] = GroundTruthJson(s.errors);
    report["ground_truth_every_point"] = GroundTruthJson(s.errors_every_point);
  }
  report["stages"] = StagesJson(run.records);
  report["occlusions_found"] = s.holes_found;
  report["stage2_cover"] = CoverJson(run.stage2);
  report["plan_choice"] = ChoiceJson(run.choice, run.stage1_end_s);
  Json passes = Json::array();
  for (const auto& r : run.records) passes.push_back(PassJson(r));
  report["passes"] = passes;
  std::vector<std::string> notes = run.notes;
  for (const auto& u : settings)
    notes.push_back(Str(u.key, " ", u.given, " is not used: ", u.note));
  report["notes"] = notes;
  return report;
}

// The free-space check on the merged cloud (robust.free_space, cloud/free_space.h): its
// rejections leave `m`, judged by `errors` (every merged point's, or empty), and go to
// DIR/free_space_rejected.ply with robust.write_rejected.
cloud::FreeSpaceStats RejectMergedInFreeSpace(const SceneConfig& c,
                                              const fs::path& dir,
                                              const std::vector<double>& errors,
                                              MergedPasses* m) {
  if (!c.robust.enabled) return {};
  cloud::PointCloud rejected;
  const cloud::FreeSpaceStats st =
      cloud::RejectInFreeSpace(m->poses,
                               c.probe.laser_plane_P,
                               c.robust.free_space,
                               errors,
                               cloud::ErrorStats{}.outlier_threshold_mm,
                               &m->cloud,
                               &rejected);
  if (st.ran && c.robust.write_rejected) cloud::WritePly(rejected, dir / "free_space_rejected.ply");
  return st;
}

}  // namespace

AdaptiveSummary RunAdaptiveScan(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  if (opt.ground_truth) CheckCoverageWork(c);  // measured after both stages
  fs::create_directories(dir);
  const RayCaster truth(c.workpiece);
  AdaptiveSummary s;
  const std::vector<SettingUse> settings = AdaptiveSettings(opt);
  if (opt.progress)
    for (const auto& u : settings)
      std::cerr << "note: " << u.key << " " << u.given << " is not used: " << u.note << "\n";
  AdaptiveRun run = RunStages(c, truth, RealPasses(c, dir, opt, &s), opt.progress);
  MergedPasses m = Merge(run.data);
  s.points_merged = m.cloud.size();
  std::vector<double> merged_errors;
  if (opt.ground_truth) {
    merged_errors = cloud::PointErrors(m.cloud, c.probe, m.poses, truth);
    s.errors_every_point = cloud::SummarizeErrors(merged_errors);
  }
  s.free_space = RejectMergedInFreeSpace(c, dir, merged_errors, &m);
  s.redundant_removed =
      planner::RemoveRedundant(c.adaptive.redundancy_cell_mm, c.probe, m.origins, &m.cloud);
  s.points = m.cloud.size();
  s.frames = static_cast<int>(m.poses.size());
  cloud::WritePly(m.cloud, dir / "cloud.ply");
  if (opt.ground_truth) {
    const std::vector<double> errors = cloud::PointErrors(m.cloud, c.probe, m.poses, truth);
    s.errors = cloud::SummarizeErrors(errors);
    cloud::WritePointErrors(errors, dir / "point_errors.f32");
    s.coverage = MeasureScanCoverage(c, truth, m.cloud, dir / "coverage.png");
  }
  s.passes = run.records;
  s.stage1_passes = run.stage1;
  s.supplementary_passes = run.supplementary;
  s.stage2_passes = static_cast<int>(run.stage2.passes.size());
  s.holes_found = run.holes;
  s.stage2 = run.stage2;
  s.choice = run.choice;
  s.path_length_mm = run.combined.path_length_mm;
  s.scan_time_s = run.combined.scan_time_s;
  WritePlanYaml(robot::ScanPattern::kAdaptive, run.records, run.combined, dir / "plan.yaml");
  planner::WriteHeightMapPlot(run.stage1_map,
                              Str("Stage-1 height map (top view, highest point per ",
                                  run.stage1_map.grid.cell.x(),
                                  " x ",
                                  run.stage1_map.grid.cell.y(),
                                  " mm cell)"),
                              dir / "height_map.png");
  WriteJson(AdaptiveReport(c, s, run, settings, opt.ground_truth), dir / "report.json");
  if (opt.html_report) WriteAdaptiveHtml(c, dir, MergedPath(run), PassNames(run.records));
  return s;
}

std::string AdaptiveSummary::BriefReport() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << "adaptive: " << stage1_passes << " stage-1 passes, " << holes_found << " occluded areas -> "
     << supplementary_passes << " supplementary passes, " << stage2_passes << " stage-2 passes ("
     << stage2.candidates << " candidates, " << stage2.rejected << " refused)\n";
  if (choice)
    os << "after stage 1: " << choice->Chosen().name << ", the cheapest of "
       << choice->candidates.size() << " candidates predicted to reach "
       << 100 * choice->target_fraction << " % (" << choice->Chosen().plan.predicted_time_s
       << " s)\n";
  os << frames << " frames, " << points << " points (" << free_space.rejected
     << " in another frame's free space and " << redundant_removed << " redundant removed), path "
     << std::setprecision(0) << path_length_mm << " mm, scan time " << std::setprecision(2)
     << scan_time_s << " s\n";
  os << "render " << std::setprecision(1) << render_seconds << " s, reconstruct "
     << reconstruct_seconds << " s\n";
  if (errors.points)
    os << std::setprecision(4) << "ground truth: rms " << errors.rms_mm << " mm, p95 "
       << errors.p95_mm << " mm, " << errors.outliers << " outliers (every merged point: rms "
       << errors_every_point.rms_mm << " mm)\n";
  if (coverage.samples)
    os << std::setprecision(2) << "coverage: " << 100 * coverage.Fraction() << " % of "
       << coverage.scannable << " scannable surface samples\n";
  return os.str();
}

namespace {

// The prediction of an adaptive plan on the exact geometry: its passes and motion.
struct PredictedPlan {
  std::vector<PassRecord> records;
  robot::ScanPlan plan;
  std::vector<planner::Prediction> predictions;
  std::optional<planner::CoverPlan> stage2;  ///< The adaptive plan's set cover.
  Json choice;                               ///< ChoiceJson (adaptive plans only).
};

// Each record's laser frames in `plan`, whose pass i is records[i] (nothing is rendered in a
// prediction, so the plan is what tells them).
void CountFrames(const robot::ScanPlan& plan, std::vector<PassRecord>* records) {
  for (auto& r : *records) r.frames = 0;
  for (const auto& f : plan.frames)
    if (f.pass >= 0 && f.pass < static_cast<int>(records->size())) ++(*records)[f.pass].frames;
}

PredictedPlan PredictAdaptive(const SceneConfig& c,
                              const RayCaster& truth,
                              const planner::PlanningContext& ctx) {
  PredictedPlan out;
  PassScanner predict = [&](const std::string&, const robot::PassSpec& p, const SensorWindow&) {
    PassData d;
    const auto pr = planner::PredictPass(truth, ctx, p, 0, true);
    // Each point as the pose and fan ray it came from: frame and column of one camera.
    for (size_t i = 0; i < pr.points.size(); ++i) {
      POVSCAN_THROW_UNLESS(pr.point_at[i][1] <= UINT16_MAX,
                           "adaptive prediction",
                           "fan ray ",
                           pr.point_at[i][1],
                           " does not fit a sensor column index");
      d.cloud.push_back({pr.points[i],
                         static_cast<uint32_t>(pr.point_at[i][0]),
                         0,
                         static_cast<uint16_t>(pr.point_at[i][1])});
    }
    d.poses_T = planner::PassPoses(ctx, p);
    out.predictions.push_back(pr);
    return d;
  };
  AdaptiveRun run = RunStages(c, truth, predict, false);
  out.records = run.records;
  CountFrames(run.combined, &out.records);
  out.plan = run.combined;
  out.stage2 = run.stage2;
  out.choice = ChoiceJson(run.choice, run.stage1_end_s);
  return out;
}

PredictedPlan PredictPattern(const SceneConfig& c,
                             const RayCaster& truth,
                             const planner::PlanningContext& ctx) {
  PredictedPlan out;
  out.plan = PlanFor(c, truth);
  const std::string why = Vet(c, out.plan);
  POVSCAN_THROW_UNLESS(why.empty(), c.file.string(), "the plan is refused: ", why);
  std::vector<RigidTransform> poses;
  for (const auto& f : out.plan.frames) {
    // Frames about a grid cell apart (the prediction marks cells).
    if (!poses.empty() &&
        (f.X_TP.translation() - poses.back().translation()).norm() < 0.9 * ctx.grid.MinCell())
      continue;
    poses.push_back(f.X_TP);
  }
  out.predictions.push_back(planner::PredictPoses(truth, ctx, poses));
  // Rasters keep the scene's fixed window, frame rate and speed.
  const SensorWindow fixed =
      planner::WindowForHeights(c.probe, c.scan.standoff_mm, ctx.z_top, ctx.z_low);
  for (size_t i = 0; i < out.plan.pass_specs.size(); ++i) {
    PassRecord r;
    r.name = PassName("pass", static_cast<int>(i));
    r.spec = out.plan.pass_specs[i];
    r.window = {fixed,
                r.spec.frame_rate_hz,
                r.spec.speed_mm_s,
                r.spec.speed_mm_s / r.spec.frame_rate_hz,
                planner::ToleranceSpacing(ctx.tolerance_mm,
                                          planner::LineStepAt(c.probe, fixed.depth_far_mm))};
    out.records.push_back(r);
  }
  CountFrames(out.plan, &out.records);
  return out;
}

}  // namespace

std::string PlanOnly(const SceneConfig& c0, robot::ScanPattern strategy, const fs::path& dir) {
  fs::create_directories(dir);
  SceneConfig c = c0;
  c.scan.pattern = strategy;
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  const planner::PlanningContext ctx =
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low, c.coverage.tolerance_mm);
  const PredictedPlan p = strategy == robot::ScanPattern::kAdaptive ? PredictAdaptive(c, truth, ctx)
                                                                    : PredictPattern(c, truth, ctx);
  WritePlanYaml(strategy, p.records, p.plan, dir / "plan.yaml");
  Json report;
  report["config"] = c.file.string();
  report["strategy"] = NameOf(robot::ScanPatternNames(), strategy);
  report["predicted_coverage"] = planner::PredictedCoverage(truth, ctx, p.predictions);
  const std::vector<char> scannable = planner::ScannableCells(truth, ctx, c.coverage);
  report["predicted_scannable_coverage"] =
      planner::PredictedCoverage(truth, ctx, p.predictions, &scannable);
  if (p.stage2) {
    report["stage2"] = CoverJson(*p.stage2);
    report["plan_choice"] = p.choice;
  }
  report["coverage_model"] =
      "the scene's exact geometry, on a " + Str(ctx.grid.MinCell()) + " mm grid";
  report["passes"] = static_cast<int>(p.records.empty() ? p.plan.passes : p.records.size());
  report["frames"] = p.plan.frames.size();
  report["path_length_mm"] = p.plan.path_length_mm;
  report["scan_time_s"] = p.plan.scan_time_s;
  Json passes = Json::array();
  for (const auto& r : p.records) passes.push_back(PassJson(r));
  report["pass_details"] = passes;
  report["notes"] = ScanNotes(c, z_top, z_low);
  WriteJson(report, dir / "plan_report.json");
  return report.dump(2) + "\n";
}

namespace {

// One raster (or the spiral) of the comparison, scanned for real into dir/name.
StrategyRow ScanStrategy(const SceneConfig& c,
                         const std::string& name,
                         robot::ScanPattern pattern,
                         double overlap,
                         robot::PassAxis direction,
                         const fs::path& dir,
                         const ScanOptions& o) {
  SceneConfig cc = c;
  cc.scan.pattern = pattern;
  cc.scan.pass_overlap = overlap;
  cc.scan.pass_direction = direction;
  const fs::path d = dir / name;
  const ScanSummary s = RunScan(cc, d, o);
  const auto& plan = s.render.plan;
  if (fs::exists(d / "coverage.png"))
    fs::copy_file(d / "coverage.png",
                  dir / ("coverage_" + name + ".png"),
                  fs::copy_options::overwrite_existing);
  return {name,
          plan.passes,
          s.render.frames,
          s.reconstruct.points,
          plan.path_length_mm,
          plan.scan_time_s,
          s.reconstruct.coverage ? s.reconstruct.coverage->Fraction() : 0,
          s.reconstruct.errors.rms_mm,
          s.reconstruct.errors.rms_mm};  // a raster keeps every point
}

}  // namespace

namespace {

// One strategy of the comparison.
struct Strategy {
  std::string name;
  robot::ScanPattern pattern;
  double overlap;
  robot::PassAxis axis;
};

// Rasters along the scene's pass direction and across it (the adaptive planner may choose either,
// so the cheapest raster is taken over both), the spiral; the adaptive strategy comes last.
std::vector<Strategy> FixedStrategies(const SceneConfig& c) {
  std::vector<Strategy> strategies;
  for (const robot::PassAxis axis :
       {c.scan.pass_direction, robot::OtherAxis(c.scan.pass_direction)})
    for (double overlap : {0.2, 0.4, 0.6})
      strategies.push_back({Str("raster_",
                                NameOf(robot::PassAxisNames(), axis),
                                "_o",
                                static_cast<int>(std::round(overlap * 100))),
                            robot::ScanPattern::kRaster,
                            overlap,
                            axis});
  strategies.push_back(
      {"spiral", robot::ScanPattern::kSpiral, c.scan.pass_overlap, c.scan.pass_direction});
  return strategies;
}

// Every strategy's size (the adaptive one's too), before the first one renders.
void CheckStrategiesSize(const SceneConfig& c, const std::vector<Strategy>& strategies) {
  std::vector<robot::ScanParams> scans;
  for (const Strategy& s : strategies) {
    scans.push_back(c.scan);
    scans.back().pattern = s.pattern;
    scans.back().pass_overlap = s.overlap;
    scans.back().pass_direction = s.axis;
  }
  CheckCompareSize(c, scans);
}

constexpr const char* kRowFile = "strategy_row.json";

void WriteRow(const StrategyRow& r, const fs::path& file) {
  Json j;
  j["name"] = r.name;
  j["passes"] = r.passes;
  j["frames"] = r.frames;
  j["points"] = r.points;
  j["path_mm"] = r.path_mm;
  j["time_s"] = r.time_s;
  j["coverage"] = r.coverage;
  j["rms_mm"] = r.rms;
  j["rms_every_point_mm"] = r.rms_every_point;
  WriteJson(j, file);
}

StrategyRow ReadRow(const fs::path& file, const std::string& name) {
  POVSCAN_THROW_UNLESS(fs::exists(file),
                       file.string(),
                       "strategy '",
                       name,
                       "' has not been run (compare-strategies --only ",
                       name,
                       ")");
  try {
    const Json j = Json::parse(ReadText(file));
    StrategyRow r{j.at("name").get<std::string>(),
                  j.at("passes").get<int>(),
                  j.at("frames").get<int>(),
                  j.at("points").get<size_t>(),
                  j.at("path_mm").get<double>(),
                  j.at("time_s").get<double>(),
                  j.at("coverage").get<double>(),
                  j.at("rms_mm").get<double>(),
                  j.value("rms_every_point_mm", j.at("rms_mm").get<double>())};
    POVSCAN_THROW_UNLESS(
        r.name == name, file.string(), "holds strategy '", r.name, "', not '", name, "'");
    return r;
  } catch (const Json::exception& e) {
    throw Error(file.string(), Str("not a strategy row: ", e.what()));
  }
}

}  // namespace

std::vector<std::string> StrategyNames(const SceneConfig& config) {
  std::vector<std::string> names;
  for (const Strategy& s : FixedStrategies(config)) names.push_back(s.name);
  names.push_back("adaptive");
  return names;
}

namespace {

// RunStrategy once the sizes are checked.
StrategyRow RunCheckedStrategy(const SceneConfig& c,
                               const std::vector<Strategy>& fixed,
                               const std::string& name,
                               const fs::path& dir,
                               const ScanOptions& opt) {
  const auto it =
      std::find_if(fixed.begin(), fixed.end(), [&](const Strategy& s) { return s.name == name; });
  fs::create_directories(dir);
  ScanOptions o = opt;
  o.max_frames.reset();
  StrategyRow row;
  if (it != fixed.end()) {
    row = ScanStrategy(c, it->name, it->pattern, it->overlap, it->axis, dir, o);
  } else {
    const AdaptiveSummary a = RunAdaptiveScan(c, dir / "adaptive", o);
    row = {"adaptive",
           static_cast<int>(a.passes.size()),
           a.frames,
           a.points,
           a.path_length_mm,
           a.scan_time_s,
           a.coverage.Fraction(),
           a.errors.rms_mm,
           a.errors_every_point.rms_mm};
    fs::copy_file(dir / "adaptive" / "coverage.png",
                  dir / "coverage_adaptive.png",
                  fs::copy_options::overwrite_existing);
  }
  WriteRow(row, dir / name / kRowFile);
  if (opt.progress) std::cerr << "compare: " << name << " done\n";
  return row;
}

}  // namespace

StrategyRow RunStrategy(const SceneConfig& c,
                        const std::string& name,
                        const fs::path& dir,
                        const ScanOptions& opt) {
  const std::vector<std::string> names = StrategyNames(c);
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string all;
    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
    throw Error("--only", Str("no strategy '", name, "': the strategies are ", all));
  }
  const std::vector<Strategy> fixed = FixedStrategies(c);
  CheckStrategiesSize(c, fixed);
  return RunCheckedStrategy(c, fixed, name, dir, opt);
}

std::vector<StrategyRow> ReadStrategyRows(const SceneConfig& c, const fs::path& dir) {
  std::vector<StrategyRow> rows;
  for (const std::string& name : StrategyNames(c))
    rows.push_back(ReadRow(dir / name / kRowFile, name));
  return rows;
}

std::string TabulateStrategies(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  const std::vector<StrategyRow> rows = ReadStrategyRows(c, dir);
  const StrategyTables t = TabulateStrategies(rows, c.scan.pass_direction);
  WriteText(dir / "strategies.csv", t.csv);
  WriteText(dir / "strategies.md", t.markdown);
  if (opt.html_report) {
    std::vector<std::string> names, verdicts;
    for (const auto& r : rows) names.push_back(r.name);
    std::istringstream md(t.markdown);
    for (std::string line; std::getline(md, line);)
      if (line.rfind("Rasters", 0) == 0) verdicts.push_back(line);
    WriteCompareHtml(c, dir, names, verdicts);
  }
  return t.markdown;
}

namespace {

// One strategy predicted on the exact geometry (as `povscan plan` predicts it).
StrategyRow PredictedRow(const SceneConfig& c0,
                         const RayCaster& truth,
                         const Strategy* s,
                         std::vector<char>* scannable) {
  SceneConfig c = c0;
  if (s) {
    c.scan.pattern = s->pattern;
    c.scan.pass_overlap = s->overlap;
    c.scan.pass_direction = s->axis;
  } else {
    c.scan.pattern = robot::ScanPattern::kAdaptive;
  }
  const auto [z_top, z_low] = RegionHeights(c, truth);
  const planner::PlanningContext ctx =
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low, c.coverage.tolerance_mm);
  const PredictedPlan p = s ? PredictPattern(c, truth, ctx) : PredictAdaptive(c, truth, ctx);
  size_t cells = 0;
  for (const auto& pr : p.predictions) cells += pr.cells.size();
  if (scannable->empty()) *scannable = planner::ScannableCells(truth, ctx, c.coverage);
  return {s ? s->name : "adaptive",
          static_cast<int>(p.records.empty() ? p.plan.passes : p.records.size()),
          static_cast<int>(p.plan.frames.size()),
          cells,
          p.plan.path_length_mm,
          p.plan.scan_time_s,
          planner::PredictedCoverage(truth, ctx, p.predictions, scannable),
          std::numeric_limits<double>::quiet_NaN(),
          std::numeric_limits<double>::quiet_NaN()};
}

}  // namespace

std::vector<StrategyRow> PredictStrategyRows(const SceneConfig& c) {
  const std::vector<Strategy> fixed = FixedStrategies(c);
  CheckStrategiesSize(c, fixed);
  const RayCaster truth(c.workpiece);
  std::vector<StrategyRow> rows;
  std::vector<char> scannable;  // the same grid for every strategy: made once
  for (const Strategy& s : fixed) rows.push_back(PredictedRow(c, truth, &s, &scannable));
  rows.push_back(PredictedRow(c, truth, nullptr, &scannable));
  return rows;
}

std::vector<StrategyRow> PredictStrategies(const SceneConfig& c, const fs::path& dir) {
  fs::create_directories(dir);
  const std::vector<StrategyRow> rows = PredictStrategyRows(c);
  const StrategyTables t = TabulateStrategies(rows, c.scan.pass_direction);
  const std::string head =
      "Predicted on the scene's exact geometry (povscan plan's model, no renders): coverage of "
      "the planning grid's scannable cells, no RMS.\n\n";
  WriteText(dir / "strategies.csv", t.csv);
  WriteText(dir / "strategies.md", head + t.markdown);
  return rows;
}

void CheckStrategies(const SceneConfig& c) { CheckStrategiesSize(c, FixedStrategies(c)); }

std::string CompareStrategies(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  const std::vector<Strategy> fixed = FixedStrategies(c);
  CheckStrategiesSize(c, fixed);
  for (const std::string& name : StrategyNames(c)) RunCheckedStrategy(c, fixed, name, dir, opt);
  return TabulateStrategies(c, dir, opt);
}

}  // namespace povscan::pipeline
