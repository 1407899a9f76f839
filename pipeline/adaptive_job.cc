#include "pipeline/adaptive_job.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "image_proc/image_file.h"
#include "planner/coverage.h"
#include "planner/height_map.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  POVSCAN_THROW_UNLESS(out.good(), p.string(), "cannot write file");
  out << text;
}

std::string PassName(const char* stage, int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%s_%02d", stage, i);
  return buf;
}

robot::ScanPlan PlanOf(const SceneConfig& c, const std::vector<robot::PassSpec>& passes) {
  return robot::PlanPasses(passes, robot::LimitsOf(c.scan, c.table), c.table);
}

// The reach, joint-limit, singularity and collision checks of a plan: "" or why it is refused.
std::string Vet(const SceneConfig& c, const robot::ScanPlan& plan) {
  try {
    std::optional<robot::ArmPlan> arm;
    if (c.robot) arm = robot::PlanArm(*c.robot, c.probe.X_FP, plan);
    CheckScanClearance(c, plan, arm ? &*arm : nullptr);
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
  planner::CoverPlan stage2;
  int holes{0}, stage1{0}, supplementary{0};
  planner::HeightMap stage1_map;
  robot::ScanPlan combined;
  double stage1_end_s{0};          ///< Time of the last stage-1 frame in the combined motion.
  std::vector<std::string> notes;  ///< ScanNotes: what the configuration cannot deliver.
};

// The window of interest a pass needs from its predicted depths; the pass slows down (same
// spacing between profiles) if the sensor cannot keep its frame rate for that window.
SensorWindow FitWindow(const SceneConfig& c,
                       const planner::Prediction& pred,
                       robot::PassSpec* pass) {
  const bool known = pred.depth_max > pred.depth_min;
  const SensorWindow w = known ? WindowForDepths(c, pred.depth_min - 8, pred.depth_max + 8)
                               : WindowForDepths(c, c.probe.near_mm, c.probe.far_mm);
  if (pass->frame_rate_hz > w.max_frame_rate_hz) {
    pass->speed_mm_s *= w.max_frame_rate_hz / pass->frame_rate_hz;
    pass->frame_rate_hz = w.max_frame_rate_hz;
  }
  return w;
}

AdaptiveRun RunStages(const SceneConfig& c,
                      const RayCaster& truth,
                      const PassScanner& scan_pass,
                      bool progress) {
  // The planner's passes all run at table angle 0; other angles would be silently ignored.
  POVSCAN_THROW_UNLESS(c.scan.table_angles.size() == 1 && c.scan.table_angles[0] == 0,
                       Str(c.file.string(), " key 'scan.table_angles'"),
                       "the adaptive strategy plans at table angle 0 only; remove table_angles "
                       "or scan with pattern raster or spiral");
  const auto [z_top, z_low] = RegionHeights(c, truth);
  const planner::PlanningContext ctx =
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low);
  AdaptiveRun run;
  // The reach, limit, singularity and collision checks of one pass on its own.
  auto accept = [&](const robot::PassSpec& p) { return Vet(c, PlanOf(c, {p})); };
  run.notes = ScanNotes(c, z_top, z_low);
  if (progress)
    for (const auto& note : run.notes) std::cerr << "note: " << note << "\n";
  auto record =
      [&](const std::string& name, const robot::PassSpec& p, const SensorWindow& w, PassData d) {
        PassRecord r;
        r.name = name;
        r.spec = p;
        r.frames = d.frames;
        r.points = d.cloud.size();
        r.predicted_depth_min = w.depth_near_mm;
        r.predicted_depth_max = w.depth_far_mm;
        run.records.push_back(r);
        run.data.push_back(std::move(d));
        if (progress)
          std::cerr << "adaptive: " << name << ": " << r.frames << " frames, " << r.points
                    << " points\n";
      };
  // Stage 1: coarse passes by the next-pass rule, each placed from the previous one's data.
  const planner::PlanningContext ctx1 = planner::WithPassAxis(ctx, planner::Stage1Axis(ctx));
  const double s1 = ctx.params.stage1_standoff_mm;
  const SensorWindow w1 = WindowForDepths(c, s1 - 1, s1 + (z_top - z_low) + 1);
  std::optional<double> last;
  double prev = 0;
  cloud::PointCloud stage1;
  for (int i = 0;; ++i) {
    auto p = planner::Stage1Pass(ctx1, i, last, prev);
    if (!p) break;
    const std::string why = accept(*p);
    POVSCAN_THROW_UNLESS(why.empty(), Str("stage-1 pass ", i), "refused: ", why);
    PassData d = scan_pass(Str("stage1/", PassName("pass", i)), *p, w1);
    last.reset();
    for (const auto& q : d.cloud)
      last = std::max(last.value_or(-1e300), q.p_W.dot(planner::AcrossUnit(ctx1)));
    prev = p->a[1 - planner::AlongAxis(ctx1)];
    stage1.insert(stage1.end(), d.cloud.begin(), d.cloud.end());
    record(Str("stage1/", PassName("pass", i)), *p, w1, std::move(d));
    ++run.stage1;
    POVSCAN_THROW_UNLESS(i < 200, "stage 1", "more than 200 passes; the region is too wide");
  }
  // Occlusions: unmeasured areas of the stage-1 height map, one supplementary pass each.
  const planner::Grid g1 = planner::Stage1Grid(ctx1);
  planner::HeightMap map = planner::BuildHeightMap(stage1, g1);
  const double floor_z = z_low - 20;
  auto holes = planner::FindHoles(map, c.adaptive.min_hole_cells);
  run.holes = static_cast<int>(holes.size());
  std::sort(holes.begin(), holes.end(), [](const auto& a, const auto& b) {
    return a.cells.size() > b.cells.size();
  });
  if (holes.size() > 12) holes.resize(12);  // the largest; stage 2 covers what remains
  {
    const RayCaster model(Workpiece{0.6, {map.ToMesh(floor_z)}});
    std::vector<robot::PassSpec> supp =
        planner::SupplementaryPasses(model, ctx1, holes, g1, accept);
    // Flown in the order (and directions) with the least transit time.
    supp = planner::OrderPasses(supp,
                                robot::LimitsOf(c.scan, c.table),
                                c.scan.turn_round,
                                accept,
                                robot::PassPose(run.records.back().spec, true));
    for (size_t k = 0; k < supp.size(); ++k) {
      robot::PassSpec& p = supp[k];
      const SensorWindow w = FitWindow(c, planner::PredictPass(model, ctx, p), &p);
      const std::string name = Str("stage1/", PassName("supp", static_cast<int>(k)));
      PassData d = scan_pass(name, p, w);
      stage1.insert(stage1.end(), d.cloud.begin(), d.cloud.end());
      record(name, p, w, std::move(d));
    }
    run.supplementary = static_cast<int>(supp.size());
  }
  run.stage1_map = planner::BuildHeightMap(stage1, g1);
  // Stage 2: the set cover on the approximate model, every pass vetted before it renders.
  const RayCaster model(Workpiece{0.6, {run.stage1_map.ToMesh(floor_z)}});
  const auto& last_pass = run.records.back().spec;
  run.stage2 = planner::PlanStage2(model, ctx, accept, robot::PassPose(last_pass, true));
  std::vector<robot::PassSpec> s2 = run.stage2.passes;
  std::vector<SensorWindow> w2;
  for (auto& p : s2) w2.push_back(FitWindow(c, planner::PredictPass(model, ctx, p), &p));
  // The whole motion, transits and table turns included, checked once more before stage 2.
  std::vector<robot::PassSpec> all;
  for (const auto& r : run.records) all.push_back(r.spec);
  all.insert(all.end(), s2.begin(), s2.end());
  run.combined = PlanOf(c, all);
  for (const auto& f : run.combined.frames)
    if (f.pass < static_cast<int>(run.records.size()))
      run.stage1_end_s = std::max(run.stage1_end_s, f.time_s);
  const std::string why = Vet(c, run.combined);
  POVSCAN_THROW_UNLESS(why.empty(), "adaptive plan", "the combined motion is refused: ", why);
  for (size_t i = 0; i < s2.size(); ++i) {
    PassData d = scan_pass(Str("stage2/", PassName("pass", static_cast<int>(i))), s2[i], w2[i]);
    record(Str("stage2/", PassName("pass", static_cast<int>(i))), s2[i], w2[i], std::move(d));
  }
  return run;
}

Json PassJson(const PassRecord& r) {
  Json j = Json::Object();
  j.Set("name", r.name);
  j.Set("stage", r.spec.stage);
  j.Set("start", Json::Array().Push(r.spec.a.x()).Push(r.spec.a.y()));
  j.Set("end", Json::Array().Push(r.spec.b.x()).Push(r.spec.b.y()));
  j.Set("z_mm", r.spec.z_mm);
  j.Set("tilt_deg", r.spec.tilt_deg);
  j.Set("facing_back", r.spec.facing_back);
  j.Set("table_deg", r.spec.table_deg);
  j.Set("speed_mm_s", r.spec.speed_mm_s);
  j.Set("frame_rate_hz", r.spec.frame_rate_hz);
  j.Set("frames", r.frames);
  j.Set("points", r.points);
  return j;
}

void WritePlanYaml(const std::string& strategy,
                   const std::vector<PassRecord>& passes,
                   const robot::ScanPlan& plan,
                   const fs::path& file) {
  std::ostringstream os;
  os << std::setprecision(10) << "# povscan plan: the passes in scan order (laser origin start and"
     << " end, world mm; tilt about the pass direction)\nstrategy: " << strategy
     << "\npath_length_mm: " << plan.path_length_mm << "\nscan_time_s: " << plan.scan_time_s
     << "\nframes: " << plan.frames.size() << "\npasses:\n";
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

void WriteHeightMapPng(const planner::HeightMap& m, const fs::path& png) {
  double lo = 1e300, hi = -1e300;
  for (double z : m.z)
    if (!std::isnan(z)) {
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  const int sx = std::max(1, static_cast<int>(std::round(4 * m.grid.cell.x())));
  const int sy = std::max(1, static_cast<int>(std::round(4 * m.grid.cell.y())));
  cv::Mat img(m.grid.ny * sy, m.grid.nx * sx, CV_8UC3);
  for (int k = 0; k < m.grid.Size(); ++k) {
    const int i = k % m.grid.nx, j = m.grid.ny - 1 - k / m.grid.nx;
    cv::Scalar col(40, 40, 220);
    if (!std::isnan(m.z[k])) {
      const double v = hi > lo ? (m.z[k] - lo) / (hi - lo) : 0.5;
      const int g = static_cast<int>(60 + 180 * v);
      col = cv::Scalar(g, g, g);
    }
    img(cv::Rect(i * sx, j * sy, sx, sy)).setTo(col);
  }
  image_proc::WriteImageFile(png, img);
}

}  // namespace

AdaptiveSummary RunAdaptiveScan(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  fs::create_directories(dir);
  const RayCaster truth(c.workpiece);
  AdaptiveSummary s;
  ScanOptions po = opt;
  po.progress = false;
  po.coverage = false;
  po.max_frames.reset();
  po.sync_tcp = false;
  PassScanner real = [&](const std::string& name, const robot::PassSpec& p, const SensorWindow& w) {
    const fs::path pd = dir / name;
    const RenderSummary r = RenderPlan(c, PlanOf(c, {p}), w, pd, po);
    const ReconstructSummary rs = ReconstructScan(pd, po);
    s.render_seconds += r.stats.wall_s;
    s.reconstruct_seconds += rs.reconstruct_seconds;
    PassData d;
    d.cloud = cloud::ReadPly(pd / "cloud.ply");
    d.frames = r.frames;
    for (const auto& f : r.plan.frames) d.poses_T.push_back(f.X_TP);
    return d;
  };
  AdaptiveRun run = RunStages(c, truth, real, opt.progress);
  // Merge: frames renumbered across passes.
  cloud::PointCloud all;
  std::vector<RigidTransform> poses;
  std::vector<Vector3d> origins;
  for (const auto& d : run.data) {
    const uint32_t base = static_cast<uint32_t>(poses.size());
    for (auto q : d.cloud) {
      q.frame += base;
      all.push_back(q);
    }
    for (const auto& X : d.poses_T) {
      poses.push_back(X);
      origins.push_back(X.translation());
    }
  }
  s.points_merged = all.size();
  s.redundant_removed = planner::RemoveRedundant(c.adaptive.redundancy_cell_mm, origins, &all);
  s.points = all.size();
  s.frames = static_cast<int>(poses.size());
  cloud::WritePly(all, dir / "cloud.ply");
  if (opt.ground_truth) {
    s.errors = cloud::SummarizeErrors(cloud::PointErrors(all, c.probe, poses, truth));
    s.coverage = MeasureScanCoverage(c, truth, all, dir / "coverage.png");
  }
  s.passes = run.records;
  s.stage1_passes = run.stage1;
  s.supplementary_passes = run.supplementary;
  s.stage2_passes = static_cast<int>(run.stage2.passes.size());
  s.holes_found = run.holes;
  s.stage2 = run.stage2;
  s.path_length_mm = run.combined.path_length_mm;
  s.scan_time_s = run.combined.scan_time_s;
  WritePlanYaml("adaptive", run.records, run.combined, dir / "plan.yaml");
  WriteHeightMapPng(run.stage1_map, dir / "height_map.png");

  Json report = Json::Object();
  report.Set("config", c.file.string());
  report.Set("strategy", "adaptive");
  report.Set("frames", s.frames);
  report.Set("points", s.points);
  report.Set("points_merged", s.points_merged);
  report.Set("redundant_removed", s.redundant_removed);
  report.Set("redundancy_cell_mm", c.adaptive.redundancy_cell_mm);
  report.Set("path_length_mm", s.path_length_mm);
  report.Set("scan_time_s", s.scan_time_s);
  report.Set("stage1_end_s", run.stage1_end_s);
  report.Set("render_seconds", s.render_seconds);
  report.Set("reconstruct_seconds", s.reconstruct_seconds);
  if (opt.ground_truth) {
    report.Set("coverage", CoverageJson(s.coverage, c.coverage));
    report.Set("ground_truth", GroundTruthJson(s.errors));
  }
  Json stages = Json::Array();
  auto stage_json = [&](const char* name, const std::string& prefix) {
    Json j = Json::Object();
    int n = 0, frames = 0;
    size_t points = 0;
    for (const auto& r : run.records)
      if (r.name.rfind(prefix, 0) == 0) {
        ++n;
        frames += r.frames;
        points += r.points;
      }
    j.Set("stage", name);
    j.Set("passes", n);
    j.Set("frames", frames);
    j.Set("points", points);
    stages.Push(j);
  };
  stage_json("1", "stage1/pass");
  stage_json("1-supplementary", "stage1/supp");
  stage_json("2", "stage2/");
  report.Set("stages", stages);
  report.Set("occlusions_found", s.holes_found);
  Json planner_json = Json::Object();
  planner_json.Set("candidates", run.stage2.candidates);
  planner_json.Set("coverable_cells", run.stage2.coverable_cells);
  planner_json.Set("covered_cells", run.stage2.covered_cells);
  planner_json.Set("predicted_fraction", run.stage2.PredictedFraction());
  planner_json.Set("rejected", run.stage2.rejected);
  planner_json.Set("pruned", run.stage2.pruned);
  planner_json.Set("improved_from", run.stage2.improved_from);
  Json why = Json::Array();
  for (const auto& w : run.stage2.rejections) why.Push(w);
  planner_json.Set("rejections", why);
  report.Set("stage2_cover", planner_json);
  Json passes = Json::Array();
  for (const auto& r : run.records) passes.Push(PassJson(r));
  report.Set("passes", passes);
  report.Set("notes", NotesJson(run.notes));
  WriteText(dir / "report.json", report.Dump() + "\n");
  return s;
}

std::string AdaptiveSummary::BriefReport() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << "adaptive: " << stage1_passes << " stage-1 passes, " << holes_found << " occluded areas -> "
     << supplementary_passes << " supplementary passes, " << stage2_passes << " stage-2 passes ("
     << stage2.candidates << " candidates, " << stage2.rejected << " refused)\n";
  os << frames << " frames, " << points << " points (" << redundant_removed
     << " redundant removed), path " << std::setprecision(0) << path_length_mm << " mm, scan time "
     << std::setprecision(2) << scan_time_s << " s\n";
  os << "render " << std::setprecision(1) << render_seconds << " s, reconstruct "
     << reconstruct_seconds << " s\n";
  if (errors.points)
    os << std::setprecision(4) << "ground truth: rms " << errors.rms_mm << " mm, p95 "
       << errors.p95_mm << " mm, " << errors.outliers << " outliers\n";
  if (coverage.samples)
    os << std::setprecision(2) << "coverage: " << 100 * coverage.Fraction() << " % of "
       << coverage.scannable << " scannable surface samples\n";
  return os.str();
}

std::string PlanOnly(const SceneConfig& c0, const std::string& strategy, const fs::path& dir) {
  POVSCAN_THROW_UNLESS(strategy == "raster" || strategy == "spiral" || strategy == "adaptive",
                       "--strategy",
                       "unknown strategy '",
                       strategy,
                       "'; expected raster | spiral | adaptive");
  fs::create_directories(dir);
  SceneConfig c = c0;
  c.scan.pattern = strategy;
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  const planner::PlanningContext ctx =
      planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low);
  std::vector<PassRecord> records;
  robot::ScanPlan plan;
  std::vector<planner::Prediction> preds;
  if (strategy == "adaptive") {
    PassScanner predict = [&](const std::string&, const robot::PassSpec& p, const SensorWindow&) {
      PassData d;
      const auto pr = planner::PredictPass(truth, ctx, p, 0, true);
      for (const auto& q : pr.points) d.cloud.push_back({q});
      preds.push_back(pr);
      return d;
    };
    AdaptiveRun run = RunStages(c, truth, predict, false);
    records = run.records;
    plan = run.combined;
  } else {
    plan = PlanFor(c, truth);
    const std::string why = Vet(c, plan);
    POVSCAN_THROW_UNLESS(why.empty(), c.file.string(), "the plan is refused: ", why);
    std::vector<RigidTransform> poses;
    for (const auto& f : plan.frames) {
      // Frames about a grid cell apart (the prediction marks cells).
      if (!poses.empty() &&
          (f.X_TP.translation() - poses.back().translation()).norm() < 0.9 * ctx.grid.MinCell())
        continue;
      poses.push_back(f.X_TP);
    }
    preds.push_back(planner::PredictPoses(truth, ctx, poses));
    for (size_t i = 0; i < plan.pass_specs.size(); ++i) {
      PassRecord r;
      r.name = PassName("pass", static_cast<int>(i));
      r.spec = plan.pass_specs[i];
      records.push_back(r);
    }
  }
  const double predicted = planner::PredictedCoverage(truth, ctx, preds);
  WritePlanYaml(strategy, records, plan, dir / "plan.yaml");
  Json report = Json::Object();
  report.Set("config", c.file.string());
  report.Set("strategy", strategy);
  report.Set("predicted_coverage", predicted);
  report.Set("coverage_model",
             "the scene's exact geometry, on a " + Str(ctx.grid.MinCell()) + " mm grid");
  report.Set("passes", static_cast<int>(records.empty() ? plan.passes : records.size()));
  report.Set("frames", plan.frames.size());
  report.Set("path_length_mm", plan.path_length_mm);
  report.Set("scan_time_s", plan.scan_time_s);
  report.Set("notes", NotesJson(ScanNotes(c, z_top, z_low)));
  const std::string text = report.Dump() + "\n";
  WriteText(dir / "plan_report.json", text);
  return text;
}

StrategyTables TabulateStrategies(const std::vector<StrategyRow>& rows,
                                  const std::string& pass_direction) {
  POVSCAN_THROW_UNLESS(!rows.empty() && rows.back().name == "adaptive",
                       "compare-strategies",
                       "the last row must be the adaptive strategy's");
  using Row = StrategyRow;
  std::ostringstream csv, md;
  csv << "strategy,passes,frames,points,path_length_mm,scan_time_s,coverage,rms_mm\n"
      << std::setprecision(10);
  md << "| strategy | passes | frames | points | path (mm) | scan time (s) | coverage | RMS (mm) "
        "|\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    csv << r.name << ',' << r.passes << ',' << r.frames << ',' << r.points << ',' << r.path_mm
        << ',' << r.time_s << ',' << r.coverage << ',' << r.rms << '\n';
    md << std::fixed << "| " << r.name << " | " << r.passes << " | " << r.frames << " | "
       << r.points << " | " << std::setprecision(0) << r.path_mm << " | " << std::setprecision(2)
       << r.time_s << " | " << std::setprecision(2) << 100 * r.coverage << " % | "
       << std::setprecision(4) << r.rms << " |\n";
  }
  const Row& ad = rows.back();
  md << "\n";
  // The cheapest raster with at least the adaptive coverage: among those along the scene's pass
  // direction, and among all.
  auto verdict = [&](const std::string& prefix, const std::string& which) {
    const Row* cheapest = nullptr;
    double best = 0;
    for (const auto& r : rows) {
      if (r.name.rfind(prefix, 0) != 0) continue;
      best = std::max(best, r.coverage);
      if (r.coverage >= ad.coverage && (!cheapest || r.time_s < cheapest->time_s)) cheapest = &r;
    }
    md << std::setprecision(2) << "Rasters " << which << ": ";
    if (cheapest)
      md << "the cheapest reaching the adaptive coverage (" << 100 * ad.coverage << " %) is "
         << cheapest->name << ", " << cheapest->time_s << " s; adaptive takes " << ad.time_s
         << " s = " << 100 * ad.time_s / cheapest->time_s << " % of it.\n";
    else
      md << "none reaches the adaptive coverage (" << 100 * ad.coverage << " %); the best covers "
         << 100 * best << " %.\n";
  };
  verdict("raster_" + pass_direction + "_", "along " + pass_direction);
  md << "\n";
  verdict("raster_", "in either direction");
  return {csv.str(), md.str()};
}

std::string CompareStrategies(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  fs::create_directories(dir);
  using Row = StrategyRow;
  std::vector<Row> rows;
  ScanOptions o = opt;
  o.max_frames.reset();
  auto scan_pattern = [&](const std::string& name,
                          const std::string& pattern,
                          double overlap,
                          const std::string& direction) {
    SceneConfig cc = c;
    cc.scan.pattern = pattern;
    cc.scan.pass_overlap = overlap;
    cc.scan.pass_direction = direction;
    const fs::path d = dir / name;
    const RenderSummary r = RenderScan(cc, d, o);
    ReconstructSummary s = ReconstructScan(d, o);
    Row row{name,
            r.plan.passes,
            r.frames,
            s.points,
            r.plan.path_length_mm,
            r.plan.scan_time_s,
            s.coverage ? s.coverage->Fraction() : 0,
            s.errors.rms_mm};
    rows.push_back(row);
    if (fs::exists(d / "coverage.png"))
      fs::copy_file(d / "coverage.png",
                    dir / ("coverage_" + name + ".png"),
                    fs::copy_options::overwrite_existing);
    if (opt.progress) std::cerr << "compare: " << name << " done\n";
  };
  // Rasters along the scene's pass direction and across it: the adaptive planner may choose
  // either, so the cheapest raster is taken over both.
  const std::string other = c.scan.pass_direction == "y" ? "x" : "y";
  for (const std::string& axis : {c.scan.pass_direction, other})
    for (double overlap : {0.2, 0.4, 0.6})
      scan_pattern(Str("raster_", axis, "_o", static_cast<int>(std::round(overlap * 100))),
                   "raster",
                   overlap,
                   axis);
  scan_pattern("spiral", "spiral", c.scan.pass_overlap, c.scan.pass_direction);
  {
    const AdaptiveSummary a = RunAdaptiveScan(c, dir / "adaptive", o);
    rows.push_back({"adaptive",
                    static_cast<int>(a.passes.size()),
                    a.frames,
                    a.points,
                    a.path_length_mm,
                    a.scan_time_s,
                    a.coverage.Fraction(),
                    a.errors.rms_mm});
    fs::copy_file(dir / "adaptive" / "coverage.png",
                  dir / "coverage_adaptive.png",
                  fs::copy_options::overwrite_existing);
  }
  const StrategyTables t = TabulateStrategies(rows, c.scan.pass_direction);
  WriteText(dir / "strategies.csv", t.csv);
  WriteText(dir / "strategies.md", t.markdown);
  return t.markdown;
}

}  // namespace povscan::pipeline
