#include "pipeline/scan_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "pipeline/files.h"
#include "pipeline/html_report.h"
#include "pipeline/image_stream.h"
#include "pipeline/render_stage.h"
#include "pipeline/scan_report.h"
#include "pipeline/sync_run.h"
#include "pipeline/work_checks.h"
#include "robot/scan_size.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

std::array<double, 2> RegionHeights(const SceneConfig& c, const RayCaster& truth) {
  return planner::RegionHeights(truth,
                                c.workpiece.Bounds(),
                                c.scan.region_min,
                                c.scan.region_max,
                                Str(c.file.string(), " key 'scan.region'"),
                                c.scan.budget);
}

std::vector<std::string> ScanNotes(const SceneConfig& c, double z_top, double z_low) {
  return planner::ScanNotes(c.probe, c.scan, c.adaptive, c.coverage, z_top, z_low);
}

SensorWindow WindowForDepths(const SceneConfig& c, double depth_near, double depth_far) {
  return planner::WindowForDepths(c.probe, depth_near, depth_far);
}

robot::ScanPlan PlanFor(const SceneConfig& c,
                        const RayCaster& truth,
                        std::optional<double> speed,
                        std::optional<int> max_frames) {
  return PlanForTop(c, RegionHeights(c, truth)[0], speed, max_frames);
}

robot::ScanPlan PlanForTop(const SceneConfig& c,
                           double z_top,
                           std::optional<double> speed,
                           std::optional<int> max_frames) {
  robot::ScanParams scan = c.scan;
  if (speed) scan.speed_mm_s = *speed;
  if (max_frames) scan.max_frames = *max_frames;
  POVSCAN_THROW_UNLESS(scan.pattern != robot::ScanPattern::kAdaptive,
                       c.file.string(),
                       "key 'scan.pattern': adaptive scans are planned from their own stage-1 "
                       "cloud (povscan scan runs both stages)");
  return robot::PlanScan(scan, z_top, LineWidthAt(c.probe, c.scan.standoff_mm), c.table);
}

robot::ClearanceReport CheckScanClearance(const SceneConfig& c,
                                          const robot::ScanPlan& plan,
                                          const robot::ArmPlan* arm,
                                          robot::ClearanceQuery query) {
  std::vector<std::string> names(c.workpiece.parts.size());
  if (c.table) names.back() = "the rotary table";
  const robot::CollisionWorld world(c.workpiece, names);
  const double margin = c.robot ? c.robot->clearance_mm : robot::RobotPlacement{}.clearance_mm;
  return robot::CheckClearance(plan,
                               robot::ProbeHousing(c.probe),
                               world,
                               margin,
                               c.robot ? &*c.robot : nullptr,
                               c.probe.X_FP,
                               arm,
                               robot::kClearanceStepS,
                               query);
}

VettedPlan VetPlan(const SceneConfig& c, const robot::ScanPlan& plan, robot::ClearanceQuery query) {
  VettedPlan v;
  if (c.robot) v.arm = robot::PlanArm(*c.robot, c.probe.X_FP, plan);
  v.clearance = CheckScanClearance(c, plan, v.arm ? &*v.arm : nullptr, query);
  return v;
}

namespace {

std::string OnOff(bool b) { return b ? "on" : "off"; }

// The settings in effect and, for each that a flag can set, what was given and what is used.
UsedSettings Settings(const SceneConfig& c,
                      const ScanOptions& o,
                      const scene_gen::RenderParams& rp,
                      std::vector<SettingUse>* uses) {
  UsedSettings u;
  u.extractor = o.extractor.value_or(c.extractor.method);
  u.extractor_plugin = o.extractor ? o.extractor_plugin : c.extractor.plugin;
  u.max_frames = o.max_frames.value_or(c.scan.max_frames);
  u.poses = o.sync_tcp ? PoseSource::kLatched : PoseSource::kPlanned;
  u.full_frame = o.full_frame;
  u.ground_truth = o.ground_truth;
  u.coverage = o.ground_truth && o.coverage;
  u.robust = o.robust.value_or(c.robust.enabled);
  u.overview_every = o.overview_every.value_or(c.overview.every);
  if (o.calibration) u.calibration = fs::absolute(*o.calibration);
  auto add = [&](std::string key, std::string given, std::string used, std::string note = "") {
    uses->push_back({std::move(key), std::move(given), std::move(used), std::move(note)});
  };
  add("extractor",
      o.extractor ? image_proc::ExtractorName(*o.extractor, o.extractor_plugin) : "",
      image_proc::ExtractorName(u.extractor, u.extractor_plugin),
      u.extractor_plugin);
  add("max_frames", o.max_frames ? Str(*o.max_frames) : "", Str(u.max_frames));
  add("poses", o.sync_tcp ? "latched" : "", NameOf(PoseSourceNames(), u.poses));
  add("processes",
      o.processes ? Str(*o.processes) : "",
      Str(rp.processes > 0 ? rp.processes : scene_gen::DefaultProcesses()));
  add("threads", o.threads ? Str(*o.threads) : "", Str(rp.threads));
  add("full_frame", o.full_frame ? "on" : "", OnOff(u.full_frame));
  add("overview_every", o.overview_every ? Str(*o.overview_every) : "", Str(u.overview_every));
  add("ground_truth", o.ground_truth ? "" : "off", OnOff(u.ground_truth));
  add("robust", o.robust ? OnOff(*o.robust) : "", OnOff(u.robust));
  add("coverage",
      o.coverage ? "" : "off",
      OnOff(u.coverage),
      o.coverage && !u.coverage ? "coverage needs the ground truth" : "");
  add("calibration",
      o.calibration ? o.calibration->string() : "",
      u.calibration.empty() ? "true probe" : u.calibration.string());
  return u;
}

// The session of `plan`: frames, images and windows, the settings, the plan's figures.
ScanSession SessionOf(const SceneConfig& c,
                      const robot::ScanPlan& plan,
                      const SensorWindow& window,
                      const ScanOptions& o) {
  ScanSession s;
  s.config = c.file;
  for (const auto& in : c.inputs) s.inputs.emplace_back(in, scene_gen::HashText(ReadText(in)));
  s.used = Settings(c, o, RenderSettings(c, o.processes, o.threads), &s.settings);
  s.window = window;
  for (const auto& m : plan.moves)
    if (std::find(m.capture.begin(), m.capture.end(), 1) != m.capture.end())
      s.frame_rate_hz = std::max(s.frame_rate_hz, m.frame_rate_hz);
  s.passes = plan.passes;
  s.path_length_mm = plan.path_length_mm;
  s.scan_time_s = plan.scan_time_s;
  s.line_width_mm = plan.line_width_mm;
  const int n_cam = static_cast<int>(c.probe.cameras.size());
  s.shard = o.shard;
  for (const auto& f : plan.frames) {
    s.frames.push_back({f.index, f.time_s, f.pass, f.table_deg, ToVPlus(f.X_TP), ToVPlus(f.X_WP)});
    if (!s.HoldsFrame(f.index)) continue;
    for (int cam = 0; cam < n_cam; ++cam) {
      const int k = static_cast<int>(cam);
      const int h = c.probe.cameras[cam].height;
      const std::string name = FrameName(f.index, cam);
      s.images.push_back({f.index,
                          cam,
                          "images/" + name + ".png",
                          "scenes/" + name + ".pov",
                          s.used.full_frame ? 0 : window.rows[k][0],
                          s.used.full_frame ? h - 1 : window.rows[k][1]});
    }
  }
  return s;
}

// The LOC/FIN chain on loopback along the plan: every frame's latched pose, into the session.
SyncFigures LatchPoses(const SceneConfig& c,
                       const robot::ScanPlan& plan,
                       const ScanOptions& o,
                       const fs::path& dir) {
  sync::ControllerParams cp = c.controller;
  if (o.latch_mode) cp.mode = *o.latch_mode;
  sync::InterpolationParams ip = c.interpolation;
  if (o.interpolate) ip.interpolate = *o.interpolate;
  const LatchRun run = RunLatching(plan, cp, dir / "latched.csv");
  const auto poses = FramePoses(plan, run, ip);
  SyncFigures y;
  y.mode = cp.mode;
  y.interpolate = ip.interpolate;
  y.triggers = run.controller.triggers;
  y.latched = run.controller.latched;
  y.overflows = run.controller.overflows;
  y.packets = run.session.stats.packets;
  y.gaps = run.session.stats.gaps.size();
  y.fin = run.session.stats.fin;
  y.report = run.session.Report();
  for (size_t i = 0; i < poses.size(); ++i) {
    // The robot's latched X_WP, brought into the part's frame with the pass's table angle (the
    // table stands still while frames are taken).
    const auto& f = plan.frames[i];
    y.frames.push_back({poses[i].ok,
                        poses[i].ok ? "" : poses[i].flag,
                        ToVPlus(f.X_TP * f.X_WP.inverse() * poses[i].X)});
    y.frames_flagged += !poses[i].ok;
  }
  return y;
}

// Checks the plan (frame rate against the window, the arm, collisions) and builds its session.
PlannedScan Plan(const SceneConfig& c,
                 robot::ScanPlan plan,
                 const SensorWindow& window,
                 const ScanOptions& o,
                 const fs::path& dir) {
  PlannedScan p;
  p.plan = std::move(plan);
  POVSCAN_THROW_UNLESS(!p.plan.frames.empty(), c.file.string(), "the scan has no frames");
  if (o.shard)
    scene_gen::CheckShardHasFrames(*o.shard, static_cast<int>(p.plan.frames.size()), "--shard");
  {
    const double frames = static_cast<double>(p.plan.frames.size());
    const int every = o.overview_every.value_or(c.overview.every);
    CheckRenderSize(c, frames, every > 0 ? std::ceil(frames / every) : 0);  // before any job
  }
  p.session = SessionOf(c, p.plan, window, o);
  const ScanSession& s = p.session;
  POVSCAN_THROW_UNLESS(s.frame_rate_hz <= window.max_frame_rate_hz + 1e-9,
                       Str(c.file.string(), " key 'scan.frame_rate'"),
                       "frame rate ",
                       s.frame_rate_hz,
                       " Hz exceeds the sensor's ",
                       window.max_frame_rate_hz,
                       " Hz for a ",
                       window.max_rows,
                       "-row window of interest (depths ",
                       window.depth_near_mm,
                       "-",
                       window.depth_far_mm,
                       " mm)");
  VettedPlan v = VetPlan(c, p.plan);
  p.arm = std::move(v.arm);
  if (p.arm)
    p.session.robot = ArmFigures{
        c.robot->arm.name, p.arm->branch, p.arm->min_wrist_margin_deg, p.arm->min_limit_margin_deg};
  p.session.clearance = v.clearance;
  p.session.arm_checked = p.arm.has_value();
  fs::create_directories(dir);
  if (o.sync_tcp) p.session.sync = LatchPoses(c, p.plan, o, dir);
  return p;
}

// The files for people beside the session: frames.csv, joints.csv and scan.v2 with a robot,
// frames_latched.csv with --sync tcp.
void WriteExports(const SceneConfig& c, const PlannedScan& p, const fs::path& dir) {
  std::ostringstream csv;
  // The probe relative to the part (table frame T, = W without a table), then the robot's X_WP.
  csv << "index,time_s,pass,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg,table_deg,"
         "world_x_mm,world_y_mm,world_z_mm,world_yaw_deg,world_pitch_deg,world_roll_deg\n"
      << std::setprecision(17);
  for (const auto& f : p.session.frames) {
    const VPlusLocation& l = f.location_T;
    const VPlusLocation& w = f.location_W;
    csv << f.index << ',' << f.time_s << ',' << f.pass << ',' << l.x << ',' << l.y << ',' << l.z
        << ',' << l.yaw << ',' << l.pitch << ',' << l.roll << ',' << f.table_deg << ',' << w.x
        << ',' << w.y << ',' << w.z << ',' << w.yaw << ',' << w.pitch << ',' << w.roll << '\n';
  }
  WriteText(dir / "frames.csv", csv.str());
  if (p.arm) {
    robot::WriteJointCsv(*p.arm, dir / "joints.csv");
    robot::WriteVPlusListing(*p.arm, p.plan, c.scan.speed_mm_s, dir / "scan.v2");
  }
  if (const auto& y = p.session.sync) {
    std::ostringstream l;
    l << "index,time_s,ok,flag,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n"
      << std::setprecision(17);
    for (size_t i = 0; i < y->frames.size(); ++i) {
      const auto& f = y->frames[i];
      const VPlusLocation& v = f.location_T;
      l << i << ',' << p.session.frames[i].time_s << ',' << (f.ok ? 1 : 0) << ','
        << (f.ok ? "-" : f.flag) << ',' << v.x << ',' << v.y << ',' << v.z << ',' << v.yaw << ','
        << v.pitch << ',' << v.roll << '\n';
    }
    WriteText(dir / "frames_latched.csv", l.str());
  }
}

RenderSummary SummaryOf(PlannedScan&& p, const scene_gen::RenderStats& stats) {
  RenderSummary r;
  r.frames = static_cast<int>(p.session.frames.size());
  r.images = static_cast<int>(p.session.images.size());
  r.overview_images = p.session.render.overview_images;
  r.stats = stats;
  r.window = p.session.window;
  r.sync_report = p.session.sync ? p.session.sync->report : "";
  r.clearance = p.session.clearance;
  r.plan = std::move(p.plan);
  r.arm = std::move(p.arm);
  return r;
}

void RecordRender(const scene_gen::RenderStats& stats,
                  const scene_gen::RenderParams& rp,
                  int overview_images,
                  ScanSession* s) {
  s->render.wall_s = stats.wall_s;
  s->render.rendered = stats.rendered;
  s->render.reused = stats.reused;
  s->render.processes = rp.processes > 0 ? rp.processes : scene_gen::DefaultProcesses();
  s->render.cpu_s = stats.child_cpu_s;
  s->render.utilisation = stats.Utilisation();
  s->render.floor_s = stats.FloorS(std::max(1u, std::thread::hardware_concurrency()));
  s->render.overview_images = overview_images;
  s->status = "rendered";
}

// The standard outputs of a scan folder, and the caller's observers.
struct Outputs {
  Outputs(const SceneConfig& c, const fs::path& dir, const ScanOptions& o, bool robust)
      : cloud(dir / "cloud.ply"),
        profiles(dir / "profiles.csv"),
        errors(dir / "point_errors.f32"),
        report(c, dir),
        progress("scan") {
    events.Subscribe(&cloud);
    events.Subscribe(&profiles);
    events.Subscribe(&errors);
    events.Subscribe(&report);
    std::error_code ec;
    fs::remove(dir / "rejected.ply", ec);  // an earlier run's
    if (robust && c.robust.write_rejected) {
      rejected.emplace(dir / "rejected.ply");
      events.Subscribe(&*rejected);
    }
    if (o.progress) events.Subscribe(&progress);
    for (auto* obs : o.observers) events.Subscribe(obs);
  }
  ScanEvents events;
  CloudWriter cloud;
  ProfileWriter profiles;
  PointErrorFile errors;
  ReportWriter report;
  std::optional<RejectedWriter> rejected;
  ProgressBar progress;
};

// The totals a stream over `session` starts from.
ScanTotals StartTotals(const SceneConfig& c, const ScanSession& s, const RayCaster& truth) {
  ScanTotals t;
  t.images = static_cast<int>(s.images.size());
  t.points_per_camera.assign(c.probe.cameras.size(), 0);
  if (s.used.coverage) t.coverage.emplace(CoverageSamples(c, truth), c.coverage.tolerance_mm);
  if (s.used.ground_truth) {
    // At most one point per sensor column and image: reserved once, so that the errors never
    // need twice their size while a growing vector moves.
    size_t columns = 0;
    for (const auto& im : s.images) columns += c.probe.cameras.at(im.camera).width;
    t.errors.reserve(columns);
  }
  return t;
}

void AnnounceStart(ScanEvents& events,
                   const ScanSession& s,
                   const std::optional<robot::ArmPlan>& arm,
                   const std::string& name,
                   const fs::path& dir) {
  events.Emit([&](ScanObserver& o) { o.OnScanStarted({s, name, dir}); });
  for (size_t i = 0; i < s.frames.size(); ++i) {
    const robot::Joints* q = arm ? &arm->samples[i].q : nullptr;
    events.Emit([&](ScanObserver& o) { o.OnFramePlanned({s.frames[i], q}); });
  }
  for (const auto& note : s.notes) events.Emit([&](ScanObserver& o) { o.OnNote({note}); });
}

int Workers() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

RenderSummary RenderScan(const SceneConfig& c, const fs::path& dir, const ScanOptions& o) {
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  PlannedScan p = Plan(c,
                       PlanForTop(c, z_top, std::nullopt, o.max_frames),
                       planner::WindowForHeights(c.probe, c.scan.standoff_mm, z_top, z_low),
                       o,
                       dir);
  p.session.notes = ScanNotes(c, z_top, z_low);
  WriteExports(c, p, dir);
  WriteSession(p.session, dir);
  const auto rp = RenderSettings(c, o.processes, o.threads);
  const auto jobs = RenderJobs(c, p, dir);
  ScanEvents events;
  ProgressBar bar("render");
  if (o.progress) events.Subscribe(&bar);
  for (auto* obs : o.observers) events.Subscribe(obs);
  events.Emit([&](ScanObserver& ob) { ob.OnScanStarted({p.session, "render", dir}); });
  for (const auto& note : p.session.notes)
    events.Emit([&](ScanObserver& ob) { ob.OnNote({note}); });
  const auto stats = RenderImages(jobs, rp, p.session, &events, {});
  RecordRender(stats, rp, static_cast<int>(jobs.size() - p.session.images.size()), &p.session);
  p.session.provenance = RenderProvenance(jobs, rp);
  WriteSession(p.session, dir);
  bar.OnDone({p.session, ScanTotals{}, 0, stats.wall_s});
  return SummaryOf(std::move(p), stats);
}

ScanSummary RunPlannedScan(const SceneConfig& c,
                           robot::ScanPlan plan,
                           const SensorWindow& window,
                           const fs::path& dir,
                           const ScanOptions& o,
                           const std::string& name) {
  const auto t0 = std::chrono::steady_clock::now();
  POVSCAN_THROW_UNLESS(!o.shard, "--shard", "only 'povscan render' renders a shard");
  const RayCaster truth(c.workpiece);
  PlannedScan p = Plan(c, std::move(plan), window, o, dir);
  if (c.scan.pattern != robot::ScanPattern::kAdaptive) {
    const auto [z_top, z_low] = RegionHeights(c, truth);
    p.session.notes = ScanNotes(c, z_top, z_low);
  }
  WriteExports(c, p, dir);
  WriteSession(p.session, dir);
  if (!image_proc::IsIdeal(c.sensor)) fs::create_directories(dir / "sensor");
  Outputs out(c, dir, o, p.session.used.robust);
  ScanTotals totals = StartTotals(c, p.session, truth);
  const ImageContext ctx = MakeImageContext(c, p.session, dir, &truth);
  AnnounceStart(out.events, p.session, p.arm, name, dir);
  const auto rp = RenderSettings(c, o.processes, o.threads);
  const auto jobs = RenderJobs(c, p, dir);
  scene_gen::RenderStats stats;
  const auto t_render = std::chrono::steady_clock::now();
  {
    ImageStream stream(ctx, &out.events, &totals, Workers());
    stats = RenderImages(jobs, rp, p.session, &out.events, [&](int i) { stream.Push(i); });
    stream.Finish();
  }
  const double tail = SecondsSince(t_render) - stats.wall_s;
  RecordRender(stats, rp, static_cast<int>(jobs.size() - p.session.images.size()), &p.session);
  p.session.provenance = RenderProvenance(jobs, rp);
  WriteSession(p.session, dir);
  out.events.Emit([&](ScanObserver& ob) {
    ob.OnDone({p.session, totals, tail, SecondsSince(t0)});
  });
  if (o.html_report) WriteScanHtml(c, p.session, dir);
  ScanSummary s;
  s.reconstruct = out.report.summary();
  s.render = SummaryOf(std::move(p), stats);
  return s;
}

ScanSummary RunScan(const SceneConfig& c, const fs::path& dir, const ScanOptions& o) {
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  return RunPlannedScan(c,
                        PlanForTop(c, z_top, std::nullopt, o.max_frames),
                        planner::WindowForHeights(c.probe, c.scan.standoff_mm, z_top, z_low),
                        dir,
                        o);
}

ReconstructSummary ReconstructScan(const fs::path& dir, const ScanOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanSession s = ReadSession(dir);
  POVSCAN_THROW_UNLESS(
      !s.shard,
      dir.string(),
      "holds shard ",
      s.shard ? s.shard->Name() : "",
      " of a scan only; merge every shard: povscan reconstruct SHARD_DIR... -o DIR");
  CheckInputsUnchanged(s);
  const SceneConfig c = LoadSceneConfig(s.config, o.limits);
  if (o.extractor) {
    s.used.extractor = *o.extractor;
    s.used.extractor_plugin = o.extractor_plugin;
    const std::string name = image_proc::ExtractorName(*o.extractor, o.extractor_plugin);
    for (auto& u : s.settings)
      if (u.key == "extractor") u = {"extractor", name, name, o.extractor_plugin};
  }
  s.used.ground_truth = o.ground_truth;
  s.used.coverage = o.ground_truth && o.coverage;
  if (o.robust) {  // else what the scan used
    s.used.robust = *o.robust;
    std::erase_if(s.settings, [](const SettingUse& u) { return u.key == "robust"; });
    s.settings.push_back({"robust", OnOff(*o.robust), OnOff(*o.robust), ""});
  }
  if (o.calibration) {  // else the calibration the scan used, if any
    s.used.calibration = fs::absolute(*o.calibration);
    for (auto& u : s.settings)
      if (u.key == "calibration")
        u = {"calibration", o.calibration->string(), s.used.calibration.string(), ""};
  }
  POVSCAN_THROW_UNLESS(s.window.rows.size() == c.probe.cameras.size(),
                       SessionFile(dir).string(),
                       "the session has ",
                       s.window.rows.size(),
                       " cameras; the probe has ",
                       c.probe.cameras.size());
  if (!image_proc::IsIdeal(c.sensor)) fs::create_directories(dir / "sensor");
  const RayCaster truth(c.workpiece);
  Outputs out(c, dir, o, s.used.robust);
  ScanTotals totals = StartTotals(c, s, truth);
  const ImageContext ctx = MakeImageContext(c, s, dir, &truth);
  AnnounceStart(out.events, s, std::nullopt, "reconstruct", dir);
  {
    ImageStream stream(ctx, &out.events, &totals, Workers());
    for (int i = 0; i < static_cast<int>(s.images.size()); ++i) stream.Push(i);
    stream.Finish();
  }
  const double seconds = SecondsSince(t0);
  out.events.Emit([&](ScanObserver& ob) { ob.OnDone({s, totals, seconds, seconds}); });
  if (o.html_report) WriteScanHtml(c, s, dir);
  return out.report.summary();
}

std::vector<planner::SurfaceSample> CoverageSamples(const SceneConfig& c, const RayCaster& truth) {
  return planner::SampleScannableSurface(truth,
                                         c.probe,
                                         c.scan.region_min,
                                         c.scan.region_max,
                                         c.scan.standoff_mm,
                                         c.coverage,
                                         c.scan.budget);
}

planner::CoverageResult MeasureScanCoverage(const SceneConfig& c,
                                            const RayCaster& truth,
                                            const cloud::PointCloud& cloud,
                                            const fs::path& png) {
  auto samples = CoverageSamples(c, truth);
  const auto r = planner::MeasureCoverage(cloud, c.coverage.tolerance_mm, &samples);
  if (!png.empty() && !samples.empty())
    planner::WriteCoverageMap(samples, c.coverage.sample_step_mm, png);
  return r;
}

std::string ReconstructSummary::BriefReport() const {
  std::ostringstream os;
  os << std::fixed << std::setprecision(4);
  os << frames << " frames, " << images << " images, " << points << " points (" << extractor
     << ")\n";
  os << "render " << std::setprecision(1) << render_seconds << " s, reconstruct "
     << reconstruct_seconds << " s\n";
  if (errors.points) {
    os << std::setprecision(4) << "ground truth: rms " << errors.rms_mm << " mm, p95 "
       << errors.p95_mm << " mm, max " << errors.max_mm << " mm, " << errors.outliers
       << " outliers > " << errors.outlier_threshold_mm << " mm\n";
    os << "off the depth edges: rms " << off_edges.rms_mm << " mm, p95 " << off_edges.p95_mm
       << " mm over " << off_edges.points << " points (" << edge_points << " at an edge)\n";
    os << "stripe: rms " << stripe.RmsPx() << " px, bias " << stripe.BiasPx() << " px, "
       << stripe.false_detections << " false detections, " << stripe.missed << " missed of "
       << stripe.truth_valid << " measurable columns";
    if (stripe.ghost_columns)
      os << "; " << stripe.ghost_detections << " false or wrong detections at an expected ghost ("
         << stripe.ghost_columns << " columns with one)";
    os << "\n";
  }
  if (rejection) {
    os << "robust: " << rejection->Rejected() << " points rejected";
    if (rejection->judged)
      os << std::setprecision(4) << ", precision " << rejection->Precision() << ", recall "
         << rejection->Recall();
    os << "\n";
  }
  if (coverage)
    os << std::setprecision(2) << "coverage: " << 100 * coverage->Fraction() << " % of "
       << coverage->scannable << " scannable surface samples (" << coverage->samples
       << " in the region)\n";
  return os.str();
}

}  // namespace povscan::pipeline
