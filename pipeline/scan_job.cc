#include "pipeline/scan_job.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <thread>

#include "cloud/ply_io.h"
#include "cloud/triangulation.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/ray_caster.h"
#include "pipeline/calibrate_job.h"
#include "pipeline/json.h"
#include "pipeline/sync_run.h"
#include "scene_gen/pov_writer.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kWindowMarginPx = 12;  // room for the stripe's flanks around the depth band

std::string FrameName(int frame, int cam) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "f%06d_cam%d", frame, cam);
  return buf;
}

class ProgressBar {
 public:
  ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled) {
    tty_ = isatty(2);
    t0_ = std::chrono::steady_clock::now();
  }
  void Update(int done, int total) {
    if (!enabled_ || total <= 0) return;
    const int pct = 100 * done / total;
    if (!tty_ && pct < last_pct_ + 10 && done != total) return;
    last_pct_ = pct;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    constexpr int kWidth = 30;
    const int filled = kWidth * done / total;
    std::cerr << (tty_ ? "\r" : "") << label_ << " [" << std::string(filled, '#')
              << std::string(kWidth - filled, '.') << "] " << done << "/" << total << "  "
              << std::fixed << std::setprecision(1) << s << " s" << (tty_ ? "" : "\n");
    if (tty_ && done == total) std::cerr << "\n";
    std::cerr.flush();
  }

 private:
  std::string label_;
  bool enabled_, tty_;
  int last_pct_{-100};
  std::chrono::steady_clock::time_point t0_;
};

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  POVSCAN_THROW_UNLESS(out.good(), p.string(), "cannot write file");
  out << text;
}

}  // namespace

std::array<double, 2> RegionHeights(const SceneConfig& c, const RayCaster& truth) {
  const auto bounds = c.workpiece.Bounds();
  const Vector2d ext = c.scan.region_max - c.scan.region_min;
  const double step = std::min(1.0, std::min(ext.x(), ext.y()) / 100);
  double top = -1e300, low = 1e300;
  for (double x = c.scan.region_min.x(); x <= c.scan.region_max.x() + 1e-9; x += step) {
    for (double y = c.scan.region_min.y(); y <= c.scan.region_max.y() + 1e-9; y += step) {
      const auto hit = truth.Cast(Vector3d(x, y, bounds.max().z() + 10), Vector3d(0, 0, -1));
      if (!hit) continue;
      top = std::max(top, hit->p_W.z());
      low = std::min(low, hit->p_W.z());
    }
  }
  POVSCAN_THROW_UNLESS(top > -1e300,
                       c.file.string(),
                       "key 'scan.region': the region [",
                       c.scan.region_min.transpose(),
                       "] - [",
                       c.scan.region_max.transpose(),
                       "] contains no part of the workpiece");
  return {top, low};
}

robot::ScanPlan PlanFor(const SceneConfig& c,
                        const RayCaster& truth,
                        std::optional<double> speed,
                        std::optional<int> max_frames) {
  robot::ScanParams scan = c.scan;
  if (speed) scan.speed_mm_s = *speed;
  if (max_frames) scan.max_frames = *max_frames;
  POVSCAN_THROW_UNLESS(scan.pattern != "adaptive",
                       c.file.string(),
                       "key 'scan.pattern': adaptive scans are planned from their own stage-1 "
                       "cloud (povscan scan runs both stages)");
  return robot::PlanScan(
      scan, RegionHeights(c, truth)[0], LineWidthAt(c.probe, c.scan.standoff_mm), c.table);
}

Json NotesJson(const std::vector<std::string>& notes) {
  Json j = Json::Array();
  for (const auto& n : notes) j.Push(n);
  return j;
}

std::vector<std::string> ScanNotes(const SceneConfig& c, double z_top, double z_low) {
  std::vector<std::string> notes;
  const double z_probe = z_top + c.scan.standoff_mm;
  if (z_probe - z_low > c.probe.far_mm)
    notes.push_back(Str("the region's surface spans z ",
                        z_low,
                        " to ",
                        z_top,
                        " mm, but at standoff ",
                        c.scan.standoff_mm,
                        " mm the probe's range ends at z ",
                        z_probe - c.probe.far_mm,
                        " mm: lower surface is not measured"));
  // A surface sample in the middle of a cell of profiles dx apart and line samples dy apart is
  // sqrt((dx/2)^2 + (dy/2)^2) from the nearest point.
  double speed = c.scan.speed_mm_s, rate = c.scan.frame_rate_hz;
  if (c.scan.pattern == "adaptive") {  // stage 2's full-resolution passes
    const auto params = planner::MakeContext(c.probe, c.scan, c.adaptive, z_top, z_low).params;
    speed = params.stage2_speed_mm_s;
    rate = params.stage2_frame_rate_hz;
  }
  const double dx = speed / rate;
  const double depth = std::min(z_probe - z_low, c.probe.far_mm);
  const double dy = LineWidthAt(c.probe, depth) / c.probe.cameras.at(0).width;
  const double gap = std::hypot(dx / 2, dy / 2);
  auto r2 = [](double v) { return std::round(v * 100) / 100; };  // for the text
  if (gap > c.coverage.tolerance_mm)
    notes.push_back(Str("profiles ",
                        dx,
                        " mm apart (",
                        speed,
                        " mm/s at ",
                        rate,
                        " Hz) and line samples ",
                        r2(dy),
                        " mm apart leave surface up to ",
                        r2(gap),
                        " mm from the nearest point, more than the coverage tolerance (",
                        c.coverage.tolerance_mm,
                        " mm): coverage will be low; slow the scan, raise its frame rate or set "
                        "coverage.tolerance_mm"));
  return notes;
}

SensorWindow ComputeSensorWindow(const SceneConfig& c, double z_top, double z_low) {
  const double z_probe = z_top + c.scan.standoff_mm;
  return WindowForDepths(c, c.scan.standoff_mm - 1.0, z_probe - z_low + 1.0);
}

SensorWindow WindowForDepths(const SceneConfig& c, double depth_near, double depth_far) {
  SensorWindow w;
  w.depth_near_mm = std::clamp(depth_near, c.probe.near_mm, c.probe.far_mm);
  w.depth_far_mm = std::clamp(depth_far, c.probe.near_mm, c.probe.far_mm);
  if (w.depth_far_mm < w.depth_near_mm) w.depth_far_mm = w.depth_near_mm;
  for (size_t k = 0; k < c.probe.cameras.size(); ++k) {
    const auto rows =
        c.probe.RowWindow(static_cast<int>(k), w.depth_near_mm, w.depth_far_mm, kWindowMarginPx);
    w.rows.push_back(rows);
    w.max_rows = std::max(w.max_rows, rows[1] - rows[0] + 1);
  }
  w.max_frame_rate_hz = c.probe.timing.MaxFrameRate(w.max_rows);
  return w;
}

namespace {

// The teaching overview: one picture per `every` frames from the fixed third camera.
int AddOverviewJobs(const SceneConfig& c,
                    const RenderSummary& out,
                    const fs::path& dir,
                    const std::string& dep_key,
                    const ScanOptions& opt,
                    std::vector<scene_gen::RenderJob>* jobs) {
  const int every = opt.overview_every ? *opt.overview_every : c.overview.every;
  if (every <= 0) return 0;
  fs::create_directories(dir / "overview");
  // Frame the part, the probe's path and the arm in every pose shown.
  Eigen::AlignedBox3d box = c.workpiece.Bounds();
  for (const auto& f : out.plan.frames) box.extend(f.X_WP.translation());
  if (out.arm) {
    for (size_t i = 0; i < out.plan.frames.size(); i += static_cast<size_t>(every))
      for (const auto& cap : robot::ArmCapsules(c.robot->arm, out.arm->samples[i].q))
        for (const Vector3d& p : {cap.a, cap.b}) {
          box.extend(c.robot->X_WB * p + Vector3d::Constant(cap.radius));
          box.extend(c.robot->X_WB * p - Vector3d::Constant(cap.radius));
        }
  }
  const CameraModel cam = scene_gen::OverviewCamera(c.overview, box);
  const double floor_z =
      std::min(c.workpiece.Bounds().min().z(), c.robot ? c.robot->X_WB.translation().z() : 1e300) -
      0.5;
  const auto housing = robot::ProbeHousing(c.probe);
  int n = 0;
  for (size_t i = 0; i < out.plan.frames.size(); i += static_cast<size_t>(every), ++n) {
    const auto& f = out.plan.frames[i];
    scene_gen::OverviewState st;
    st.X_WP = f.X_WP;
    st.table_deg = f.table_deg;
    st.housing_P = housing;
    if (out.arm) {
      st.arm_W = robot::ArmCapsules(c.robot->arm, out.arm->samples[i].q);
      for (auto& cap : st.arm_W) {
        cap.a = c.robot->X_WB * cap.a;
        cap.b = c.robot->X_WB * cap.b;
      }
    }
    char name[32];
    std::snprintf(name, sizeof(name), "overview_%04d", n);
    scene_gen::RenderJob j;
    j.scene_file = dir / "overview" / (std::string(name) + ".pov");
    j.scene_text =
        scene_gen::OverviewScene(cam, c.probe, st, c.table, floor_z, "../scenes/workpiece.inc");
    j.image_file = dir / "overview" / (std::string(name) + ".png");
    j.width = cam.width;
    j.height = cam.height;
    j.dependency_key = dep_key;
    j.display = true;
    jobs->push_back(std::move(j));
  }
  return n;
}

}  // namespace

robot::ClearanceReport CheckScanClearance(const SceneConfig& c,
                                          const robot::ScanPlan& plan,
                                          const robot::ArmPlan* arm) {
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
                               arm);
}

RenderSummary RenderScan(const SceneConfig& c, const fs::path& dir, const ScanOptions& opt) {
  const RayCaster truth(c.workpiece);
  const auto [z_top, z_low] = RegionHeights(c, truth);
  if (opt.progress)
    for (const auto& note : ScanNotes(c, z_top, z_low)) std::cerr << "note: " << note << "\n";
  return RenderPlan(c,
                    PlanFor(c, truth, std::nullopt, opt.max_frames),
                    ComputeSensorWindow(c, z_top, z_low),
                    dir,
                    opt);
}

RenderSummary RenderPlan(const SceneConfig& c,
                         robot::ScanPlan plan,
                         const SensorWindow& window,
                         const fs::path& dir,
                         const ScanOptions& opt) {
  RenderSummary out;
  out.window = window;
  out.plan = std::move(plan);
  double rate = 0;
  for (const auto& m : out.plan.moves)
    if (std::find(m.capture.begin(), m.capture.end(), 1) != m.capture.end())
      rate = std::max(rate, m.frame_rate_hz);
  POVSCAN_THROW_UNLESS(rate <= out.window.max_frame_rate_hz + 1e-9,
                       Str(c.file.string(), " key 'scan.frame_rate'"),
                       "frame rate ",
                       rate,
                       " Hz exceeds the sensor's ",
                       out.window.max_frame_rate_hz,
                       " Hz for a ",
                       out.window.max_rows,
                       "-row window of interest (depths ",
                       out.window.depth_near_mm,
                       "-",
                       out.window.depth_far_mm,
                       " mm)");
  POVSCAN_THROW_UNLESS(!out.plan.frames.empty(), c.file.string(), "the scan has no frames");
  fs::create_directories(dir);
  if (c.robot) {
    // Checks before anything renders: every frame reachable, within limits, away from
    // singularities.
    out.arm = robot::PlanArm(*c.robot, c.probe.X_FP, out.plan);
    robot::WriteJointCsv(*out.arm, dir / "joints.csv");
    robot::WriteVPlusListing(*out.arm, out.plan, c.scan.speed_mm_s, dir / "scan.v2");
  }
  // Collisions: the probe (and the arm) against the part and the table, along the whole path.
  out.clearance = CheckScanClearance(c, out.plan, out.arm ? &*out.arm : nullptr);

  fs::create_directories(dir / "scenes");
  fs::create_directories(dir / "images");
  const std::string workpiece_inc = scene_gen::WorkpieceInclude(c.workpiece);
  const fs::path inc_path = dir / "scenes" / "workpiece.inc";
  {
    std::ifstream in(inc_path);
    const std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (old != workpiece_inc) WriteText(inc_path, workpiece_inc);
  }
  // Cameras with lens distortion render through a mesh camera whose include is written here.
  std::vector<std::array<int, 2>> rendered_rows = out.window.rows;
  if (opt.full_frame)
    for (size_t k = 0; k < rendered_rows.size(); ++k)
      rendered_rows[k] = {0, c.probe.cameras[k].height - 1};
  const std::string lens_key = scene_gen::WriteLensIncludes(
      c.probe, rendered_rows, c.render.supersample, c.render.antialias, dir / "scenes");
  const std::string dep_key =
      scene_gen::HashText(workpiece_inc + scene_gen::TemplatesKey() + lens_key);

  std::vector<scene_gen::RenderJob> jobs;
  std::ostringstream frames_csv;
  // The probe relative to the part (table frame T, = W without a table), then the robot's X_WP.
  frames_csv << "index,time_s,pass,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg,table_deg,"
                "world_x_mm,world_y_mm,world_z_mm,world_yaw_deg,world_pitch_deg,world_roll_deg\n"
             << std::setprecision(17);
  for (const auto& f : out.plan.frames) {
    const VPlusLocation l = ToVPlus(f.X_TP), w = ToVPlus(f.X_WP);
    frames_csv << f.index << ',' << f.time_s << ',' << f.pass << ',' << l.x << ',' << l.y << ','
               << l.z << ',' << l.yaw << ',' << l.pitch << ',' << l.roll << ',' << f.table_deg
               << ',' << w.x << ',' << w.y << ',' << w.z << ',' << w.yaw << ',' << w.pitch << ','
               << w.roll << '\n';
    for (size_t k = 0; k < c.probe.cameras.size(); ++k) {
      const int cam = static_cast<int>(k);
      scene_gen::RenderJob j;
      j.scene_file = dir / "scenes" / (FrameName(f.index, cam) + ".pov");
      j.scene_text =
          scene_gen::FrameScene(c.probe, cam, f.X_TP, c.workpiece.albedo, "workpiece.inc");
      j.image_file = dir / "images" / (FrameName(f.index, cam) + ".png");
      j.width = c.probe.cameras[k].width;
      j.height = c.probe.cameras[k].height;
      j.first_row = opt.full_frame ? 0 : out.window.rows[k][0];
      j.last_row = opt.full_frame ? j.height - 1 : out.window.rows[k][1];
      j.dependency_key = dep_key;
      j.mesh_camera = c.probe.cameras[k].distortion.Any();
      jobs.push_back(std::move(j));
    }
  }
  WriteText(dir / "frames.csv", frames_csv.str());
  out.overview_images = AddOverviewJobs(c, out, dir, dep_key, opt, &jobs);

  scene_gen::RenderParams rp = c.render;
  if (opt.processes) rp.processes = *opt.processes;
  if (opt.threads) rp.threads = *opt.threads;
  ProgressBar bar("render", opt.progress);
  out.stats = scene_gen::RenderAll(jobs, rp, [&](int d, int t) { bar.Update(d, t); });
  out.frames = static_cast<int>(out.plan.frames.size());
  out.images = static_cast<int>(jobs.size()) - out.overview_images;

  std::ostringstream manifest;
  manifest << std::setprecision(10);
  manifest << "# povscan scan manifest\nconfig: \"" << c.file.string() << "\"\n"
           << "frames: " << out.frames << "\ncameras: " << c.probe.cameras.size() << "\n"
           << "window_rows: [";
  for (size_t k = 0; k < out.window.rows.size(); ++k)
    manifest << (k ? ", " : "") << "[" << out.window.rows[k][0] << ", " << out.window.rows[k][1]
             << "]";
  manifest << "]\nwindow_depth_mm: [" << out.window.depth_near_mm << ", " << out.window.depth_far_mm
           << "]\nmax_frame_rate_hz: " << out.window.max_frame_rate_hz
           << "\nframe_rate_hz: " << rate << "\npasses: " << out.plan.passes
           << "\npath_length_mm: " << out.plan.path_length_mm
           << "\nscan_time_s: " << out.plan.scan_time_s
           << "\nline_width_mm: " << out.plan.line_width_mm
           << "\nrender_seconds: " << out.stats.wall_s << "\nrendered: " << out.stats.rendered
           << "\nreused: " << out.stats.reused << "\nrender_processes: "
           << (rp.processes > 0 ? rp.processes : scene_gen::DefaultProcesses())
           << "\npovray_cpu_utilisation: " << out.stats.Utilisation() << "\n";
  if (opt.sync_tcp) {
    sync::ControllerParams cp = c.controller;
    if (opt.latch_mode) cp.mode = *opt.latch_mode;
    sync::InterpolationParams ip = c.interpolation;
    if (opt.interpolate) ip.interpolate = *opt.interpolate;
    const LatchRun run = RunLatching(out.plan, cp, dir / "latched.csv");
    const auto poses = FramePoses(out.plan, run, ip);
    std::ostringstream csv;
    csv << "index,time_s,ok,flag,x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg\n"
        << std::setprecision(17);
    int flagged = 0;
    for (size_t i = 0; i < poses.size(); ++i) {
      // The robot's latched X_WP, brought into the part's frame with the pass's table angle
      // (the table stands still while frames are taken).
      const auto& f = out.plan.frames[i];
      const VPlusLocation l = ToVPlus(f.X_TP * f.X_WP.inverse() * poses[i].X);
      flagged += !poses[i].ok;
      csv << i << ',' << out.plan.frames[i].time_s << ',' << (poses[i].ok ? 1 : 0) << ','
          << (poses[i].ok ? "-" : poses[i].flag) << ',' << l.x << ',' << l.y << ',' << l.z << ','
          << l.yaw << ',' << l.pitch << ',' << l.roll << '\n';
    }
    WriteText(dir / "frames_latched.csv", csv.str());
    manifest << "poses: latched\nsync:\n  mode: " << sync::LatchModeName(cp.mode)
             << "\n  interpolate: " << (ip.interpolate ? "true" : "false")
             << "\n  triggers: " << run.controller.triggers
             << "\n  latched: " << run.controller.latched
             << "\n  overflows: " << run.controller.overflows
             << "\n  packets: " << run.session.stats.packets
             << "\n  gaps: " << run.session.stats.gaps.size()
             << "\n  fin: " << (run.session.stats.fin ? "true" : "false")
             << "\n  frames_flagged: " << flagged << "\n";
    out.sync_report = run.session.Report();
  }
  if (out.arm) {
    manifest << "robot:\n  model: " << c.robot->arm.name << "\n  branch: " << out.arm->branch
             << "\n  min_wrist_margin_deg: " << out.arm->min_wrist_margin_deg
             << "\n  min_limit_margin_deg: " << out.arm->min_limit_margin_deg << "\n";
  }
  const auto& cl = out.clearance;
  manifest << "clearance:\n  min_mm: " << cl.closest.distance_mm << "\n  body: \""
           << cl.closest.body << "\"\n  obstacle: \"" << cl.closest.obstacle
           << "\"\n  time_s: " << cl.time_s << "\n  frame: " << cl.frame
           << "\n  margin_mm: " << cl.margin_mm << "\n  poses_checked: " << cl.poses_checked
           << "\n  arm: " << (out.arm ? "true" : "false") << "\n";
  WriteText(dir / "scan.yaml", manifest.str());
  return out;
}

namespace {

struct Manifest {
  fs::path config;
  std::vector<std::array<int, 2>> rows;
  double render_seconds{0};
  YAML::Node raw;
};

Manifest ReadManifest(const fs::path& dir) {
  const fs::path file = dir / "scan.yaml";
  POVSCAN_THROW_UNLESS(fs::exists(file),
                       dir.string(),
                       "no scan.yaml here; run 'povscan render CONFIG -o DIR' first");
  const YamlNode root = LoadYamlFile(file);
  Manifest m;
  m.raw = root.raw();
  m.config = root.Child("config").AsString();
  for (const YamlNode& r : root.Child("window_rows").Elements()) {
    const auto v = r.AsVector2();
    m.rows.push_back({static_cast<int>(v.x()), static_cast<int>(v.y())});
  }
  m.render_seconds = root.Child("render_seconds").AsDouble();
  return m;
}

std::vector<RigidTransform> ReadFrames(const fs::path& file) {
  std::vector<RigidTransform> poses;
  for (const CsvRow& r : ReadCsv(file, "index,time_s,pass,", 16)) {
    POVSCAN_THROW_UNLESS(static_cast<size_t>(r.Number(0)) == poses.size(),
                         r.where,
                         "frame index ",
                         r.cells[0],
                         " out of order");
    poses.push_back(ToTransform(
        {r.Number(3), r.Number(4), r.Number(5), r.Number(6), r.Number(7), r.Number(8)}));
  }
  return poses;
}

void ReadLatchedFrames(const fs::path& file,
                       std::vector<RigidTransform>* poses,
                       std::vector<bool>* usable) {
  for (const CsvRow& r : ReadCsv(file, "index,time_s,ok,", 10)) {
    const size_t i = static_cast<size_t>(r.Number(0));
    POVSCAN_THROW_UNLESS(i < poses->size(), r.where, "frame ", i, " is not in frames.csv");
    (*usable)[i] = r.cells[2] == "1";
    (*poses)[i] =
        ToTransform({r.Number(4), r.Number(5), r.Number(6), r.Number(7), r.Number(8), r.Number(9)});
  }
}

}  // namespace

ReconstructSummary ReconstructScan(const fs::path& dir, const ScanOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const Manifest man = ReadManifest(dir);
  const SceneConfig c = LoadSceneConfig(man.config);
  const std::vector<RigidTransform> poses = ReadFrames(dir / "frames.csv");
  // The poses the cloud is built with: the planned (true) ones, or the latched ones (--sync tcp).
  std::vector<RigidTransform> used = poses;
  std::vector<bool> usable(poses.size(), true);
  const bool latched = man.raw["poses"] && man.raw["poses"].as<std::string>() == "latched";
  if (latched) ReadLatchedFrames(dir / "frames_latched.csv", &used, &usable);
  image_proc::ExtractorParams ep = c.extractor;
  if (opt.extractor) ep.method = *opt.extractor;
  const int n_cam = static_cast<int>(c.probe.cameras.size());
  POVSCAN_THROW_UNLESS(static_cast<int>(man.rows.size()) == n_cam,
                       (dir / "scan.yaml").string(),
                       "window_rows lists ",
                       man.rows.size(),
                       " cameras; the probe has ",
                       n_cam);
  const RayCaster truth(c.workpiece);
  // The probe to triangulate with: the true one, or a calibration's estimate (issue #13).
  const Probe recon_probe = opt.calibration ? CalibratedProbe(c, *opt.calibration) : c.probe;

  ReconstructSummary s;
  s.frames = static_cast<int>(poses.size());
  s.images = s.frames * n_cam;
  s.render_seconds = man.render_seconds;
  s.extractor = image_proc::MethodName(ep.method);
  s.points_per_camera.assign(n_cam, 0);

  const image_proc::SensorParams ideal;
  const bool noisy =
      c.sensor.psf_sigma_px != ideal.psf_sigma_px || c.sensor.ambient != ideal.ambient ||
      c.sensor.full_well_e != ideal.full_well_e ||
      c.sensor.dark_offset_dn != ideal.dark_offset_dn ||
      c.sensor.speckle_contrast != ideal.speckle_contrast || c.sensor.bit_depth != ideal.bit_depth;
  if (noisy) {
    fs::create_directories(dir / "sensor");
    if (!c.extractor.background) ep.background = -1;  // a dark level and ambient light: estimate it
  }
  std::vector<cloud::PointCloud> per_image(s.images);
  std::vector<cloud::StripeComparison> comparisons(s.images);
  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  ProgressBar bar("reconstruct", opt.progress);
  auto worker = [&] {
    try {
      for (int i = next++; i < s.images; i = next++) {
        const int frame = i / n_cam, cam = i % n_cam;
        const fs::path img = dir / "images" / (FrameName(frame, cam) + ".png");
        const cv::Mat raw = cv::imread(img.string(), cv::IMREAD_UNCHANGED);
        POVSCAN_THROW_UNLESS(
            !raw.empty(), img.string(), "missing or unreadable image; rerun render");
        cv::Mat f = image_proc::ToFloatImage(raw);
        if (noisy) {
          // The sensor model, seeded per image; the digital image is kept with its bit depth.
          const cv::Mat dn = image_proc::ApplySensor(f, c.sensor, static_cast<uint64_t>(i) + 1);
          image_proc::WriteDigitalImage(
              dn, c.sensor.bit_depth, dir / "sensor" / (FrameName(frame, cam) + ".tif"));
          f = image_proc::NormalizeDigital(dn, c.sensor.bit_depth);
        }
        const auto& rows = man.rows[cam];
        const auto profile = image_proc::ExtractStripe(f, ep, rows[0], rows[1]);
        if (usable[frame])
          cloud::AddProfile(recon_probe, cam, used[frame], frame, profile, &per_image[i]);
        if (opt.ground_truth) {
          const auto t = cloud::TrueStripe(c.probe, cam, poses[frame], truth, rows[0], rows[1]);
          comparisons[i] = cloud::CompareStripe(profile, t);
        }
        bar.Update(++done, s.images);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = s.images;
    }
  };
  const int n_threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> threads;
  for (int t = 0; t < n_threads; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);

  cloud::PointCloud all;
  for (int i = 0; i < s.images; ++i) {
    all.insert(all.end(), per_image[i].begin(), per_image[i].end());
    s.points_per_camera[i % n_cam] += per_image[i].size();
    s.stripe.Add(comparisons[i]);
  }
  s.points = all.size();
  s.poses = latched ? "latched" : "true";
  for (bool u : usable) s.frames_flagged += !u;
  cloud::WritePly(all, dir / "cloud.ply");
  if (opt.ground_truth) {
    const std::vector<double> errors = cloud::PointErrors(all, c.probe, poses, truth);
    s.errors = cloud::SummarizeErrors(errors);
    // Every outlier, for looking into: where it came from and how far off it is.
    std::ostringstream csv;
    csv << "frame,camera,column,row,intensity,x_mm,y_mm,z_mm,error_mm\n" << std::setprecision(10);
    for (size_t i = 0; i < all.size(); ++i) {
      if (!(std::abs(errors[i]) <= s.errors.outlier_threshold_mm)) {
        const auto& q = all[i];
        csv << q.frame << ',' << int(q.camera) << ',' << q.column << ',' << q.row << ','
            << q.intensity << ',' << q.p_W.x() << ',' << q.p_W.y() << ',' << q.p_W.z() << ','
            << errors[i] << '\n';
      }
    }
    WriteText(dir / "outliers.csv", csv.str());
    if (opt.coverage) s.coverage = MeasureScanCoverage(c, truth, all, dir / "coverage.png");
  }
  s.reconstruct_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Json report = Json::Object();
  report.Set("config", c.file.string());
  report.Set("calibration", opt.calibration ? opt.calibration->string() : "true probe");
  report.Set("frames", s.frames);
  report.Set("images", s.images);
  report.Set("points", s.points);
  Json per_cam = Json::Array();
  for (size_t n : s.points_per_camera) per_cam.Push(n);
  report.Set("points_per_camera", per_cam);
  report.Set("extractor", s.extractor);
  report.Set("sensor", noisy ? "model (see sensor/*.tif)" : "ideal");
  report.Set("poses", s.poses);
  if (const YAML::Node r = man.raw["robot"]) {
    Json rj = Json::Object();
    rj.Set("model", r["model"].as<std::string>());
    rj.Set("branch", r["branch"].as<std::string>());
    rj.Set("min_wrist_margin_deg", r["min_wrist_margin_deg"].as<double>());
    rj.Set("min_limit_margin_deg", r["min_limit_margin_deg"].as<double>());
    report.Set("robot", rj);
  }
  if (const YAML::Node cl = man.raw["clearance"]) {
    Json cj = Json::Object();
    cj.Set("min_mm", cl["min_mm"].as<double>());
    cj.Set("body", cl["body"].as<std::string>());
    cj.Set("obstacle", cl["obstacle"].as<std::string>());
    cj.Set("time_s", cl["time_s"].as<double>());
    cj.Set("frame", cl["frame"].as<double>());
    cj.Set("margin_mm", cl["margin_mm"].as<double>());
    cj.Set("poses_checked", cl["poses_checked"].as<double>());
    cj.Set("arm_checked", cl["arm"].as<bool>());
    report.Set("clearance", cj);
  }
  if (latched) {
    Json sy = Json::Object();
    const YAML::Node n = man.raw["sync"];
    sy.Set("mode", n["mode"].as<std::string>());
    sy.Set("interpolate", n["interpolate"].as<bool>());
    for (const char* k : {"triggers", "latched", "overflows", "packets", "gaps", "frames_flagged"})
      sy.Set(k, n[k].as<double>());
    sy.Set("fin", n["fin"].as<bool>());
    report.Set("sync", sy);
  }
  report.Set("render_seconds", s.render_seconds);
  report.Set("reconstruct_seconds", s.reconstruct_seconds);
  report.Set("frames_per_second",
             s.frames / std::max(1e-9, s.render_seconds + s.reconstruct_seconds));
  Json scan = Json::Object();
  for (const char* k : {"frame_rate_hz",
                        "max_frame_rate_hz",
                        "passes",
                        "path_length_mm",
                        "scan_time_s",
                        "line_width_mm",
                        "rendered",
                        "reused",
                        "render_processes",
                        "povray_cpu_utilisation"})
    if (man.raw[k]) scan.Set(k, man.raw[k].as<double>());
  Json rows = Json::Array();
  for (const auto& r : man.rows) rows.Push(Json::Array().Push(r[0]).Push(r[1]));
  scan.Set("window_rows", rows);
  report.Set("scan", scan);
  {
    const auto [z_top, z_low] = RegionHeights(c, truth);
    report.Set("notes", NotesJson(ScanNotes(c, z_top, z_low)));
  }
  if (opt.ground_truth) {
    report.Set("ground_truth", GroundTruthJson(s.errors));
    Json st = Json::Object();
    st.Set("truth_valid_columns", s.stripe.truth_valid);
    st.Set("truth_unmeasurable_columns", s.stripe.truth_unmeasurable);
    st.Set("detected", s.stripe.detected);
    st.Set("matched", s.stripe.matched);
    st.Set("false_detections", s.stripe.false_detections);
    st.Set("wrong", s.stripe.wrong);
    st.Set("missed", s.stripe.missed);
    st.Set("rms_px", s.stripe.RmsPx());
    st.Set("bias_px", s.stripe.BiasPx());
    Json flags = Json::Object();
    for (int f = 0; f < 5; ++f)
      flags.Set(cloud::TruthFlagName(static_cast<cloud::TruthFlag>(f)), s.stripe.by_flag[f]);
    st.Set("truth_crossings", flags);
    report.Set("stripe", st);
    if (s.coverage) report.Set("coverage", CoverageJson(*s.coverage, c.coverage));
  }
  WriteText(dir / "report.json", report.Dump() + "\n");
  return s;
}

planner::CoverageResult MeasureScanCoverage(const SceneConfig& c,
                                            const RayCaster& truth,
                                            const cloud::PointCloud& cloud,
                                            const fs::path& png) {
  auto samples = planner::SampleScannableSurface(
      truth, c.probe, c.scan.region_min, c.scan.region_max, c.scan.standoff_mm, c.coverage);
  const auto r = planner::MeasureCoverage(cloud, c.coverage.tolerance_mm, &samples);
  if (!png.empty() && !samples.empty())
    planner::WriteCoverageMap(samples, c.coverage.sample_step_mm, png);
  return r;
}

Json GroundTruthJson(const cloud::ErrorStats& e) {
  Json gt = Json::Object();
  gt.Set("rms_mm", e.rms_mm);
  gt.Set("mean_mm", e.mean_mm);
  gt.Set("p95_mm", e.p95_mm);
  gt.Set("max_mm", e.max_mm);
  gt.Set("outliers", e.outliers);
  gt.Set("outlier_threshold_mm", e.outlier_threshold_mm);
  gt.Set("no_surface", e.no_surface);
  return gt;
}

Json CoverageJson(const planner::CoverageResult& r, const planner::CoverageParams& p) {
  Json j = Json::Object();
  j.Set("fraction", r.Fraction());
  j.Set("samples", r.samples);
  j.Set("scannable", r.scannable);
  j.Set("covered", r.covered);
  j.Set("covered_unscannable", r.covered_unscannable);
  j.Set("tolerance_mm", p.tolerance_mm);
  j.Set("sample_step_mm", p.sample_step_mm);
  return j;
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
    os << "stripe: rms " << stripe.RmsPx() << " px, bias " << stripe.BiasPx() << " px, "
       << stripe.false_detections << " false detections, " << stripe.missed << " missed of "
       << stripe.truth_valid << " measurable columns\n";
  }
  if (coverage)
    os << std::setprecision(2) << "coverage: " << 100 * coverage->Fraction() << " % of "
       << coverage->scannable << " scannable surface samples (" << coverage->samples
       << " in the region)\n";
  return os.str();
}

}  // namespace povscan::pipeline
