#include "pipeline/sync_study.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cloud/ground_truth.h"
#include "core/error.h"
#include "core/ray_caster.h"
#include "pipeline/files.h"
#include "pipeline/scan_job.h"
#include "pipeline/sync_run.h"
#include "plot/line_plot.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

// The true stripe points of one frame, in the probe frame, with their world positions.
struct FramePoints {
  std::vector<Vector3d> p_P, p_W;
};

// Exact stripe points of every frame (camera 0), every column_step-th column.
std::vector<FramePoints> TruePoints(const SceneConfig& c,
                                    const RayCaster& truth,
                                    const robot::ScanPlan& plan,
                                    int column_step) {
  std::vector<FramePoints> points(plan.frames.size());
  for (size_t f = 0; f < plan.frames.size(); ++f) {
    // The truth is cast relative to the part (X_TP); the error is measured in the world, where
    // the controller latches X_WP.
    const auto& fr = plan.frames[f];
    const auto stripe = cloud::TrueStripe(c.probe, 0, fr.X_TP, truth, 0, -1);
    const RigidTransform X_PT = fr.X_TP.inverse();
    for (size_t u = 0; u < stripe.size(); u += static_cast<size_t>(column_step))
      for (const auto& t : stripe[u])
        if (t.flag == cloud::TruthFlag::kValid) {
          const Eigen::Vector3d p_P = X_PT * t.p_W;
          points[f].p_P.push_back(p_P);
          points[f].p_W.push_back(fr.X_WP * p_P);
        }
  }
  return points;
}

// One cell of the study: the true points placed with the poses that `ip` gives from the latched
// track, against where they truly are.
SyncStudyRow Measure(const robot::ScanPlan& plan,
                     const LatchRun& run,
                     const std::vector<FramePoints>& points,
                     const sync::ControllerParams& cp,
                     const sync::InterpolationParams& ip,
                     double speed) {
  const auto poses = FramePoses(plan, run, ip);
  SyncStudyRow r;
  r.speed_mm_s = speed;
  r.mode = sync::LatchModeName(cp.mode);
  r.interpolate = ip.interpolate;
  r.latency_ms = ip.latency_s * 1e3;
  r.frames = plan.frames.size();
  r.triggers = run.controller.triggers;
  r.latched = run.controller.latched;
  std::vector<double> err;
  for (size_t f = 0; f < poses.size(); ++f) {
    if (!poses[f].ok) {
      ++r.frames_flagged;
      continue;
    }
    for (size_t k = 0; k < points[f].p_P.size(); ++k)
      err.push_back((poses[f].X * points[f].p_P[k] - points[f].p_W[k]).norm());
  }
  const cloud::ErrorStats s = cloud::SummarizeErrors(err);
  r.points = err.size();
  r.rms_mm = s.rms_mm;
  r.p95_mm = s.p95_mm;
  r.max_mm = s.max_mm;
  const double worst_delay_s = cp.mode == sync::LatchMode::kInterrupt
                                   ? cp.interrupt_max_delay_ms * 1e-3
                                   : cp.cycle_ms * 1e-3;
  r.predicted_mm = speed * worst_delay_s;
  return r;
}

// Every mode at one speed: one latching run each, measured raw, interpolated, and interpolated
// with the latency correction for the timer rounding its stamps down (by half a tick on average).
void StudySpeed(const SceneConfig& c,
                const RayCaster& truth,
                double speed,
                const SyncStudyOptions& opt,
                const fs::path& dir,
                std::vector<SyncStudyRow>* rows) {
  const robot::ScanPlan plan = PlanFor(c, truth, speed);
  const std::vector<FramePoints> points = TruePoints(c, truth, plan, opt.column_step);
  for (auto mode : opt.modes) {
    sync::ControllerParams cp = c.controller;
    cp.mode = mode;
    const fs::path csv = dir / Str("latched_", speed, "mm_s_", sync::LatchModeName(mode), ".csv");
    const LatchRun run = RunLatching(plan, cp, csv);
    for (int variant = 0; variant < 3; ++variant) {
      sync::InterpolationParams ip = c.interpolation;
      ip.interpolate = variant > 0;
      ip.timer_resolution_s = cp.timer_resolution_ms * 1e-3;
      if (variant == 2) ip.latency_s = 0.5 * ip.timer_resolution_s;
      const SyncStudyRow r = Measure(plan, run, points, cp, ip, speed);
      rows->push_back(r);
      if (opt.progress)
        std::cerr << "sync-study: " << speed << " mm/s " << r.mode
                  << (r.interpolate ? " interpolated" : " raw") << " latency " << r.latency_ms
                  << " ms: rms " << r.rms_mm << " mm, max " << r.max_mm << " mm, " << r.latched
                  << "/" << r.triggers << " latched\n";
    }
  }
}

void WriteTables(const SceneConfig& c, const std::vector<SyncStudyRow>& rows, const fs::path& dir) {
  std::ostringstream csv, md;
  csv << "speed_mm_s,mode,interpolate,latency_ms,frames,frames_flagged,triggers,latched,points,"
         "rms_mm,p95_mm,max_mm,predicted_mm\n";
  md << "# Synchronisation study\n\nConfig: `" << c.file.string() << "`, frame rate "
     << c.scan.frame_rate_hz << " Hz. Registration error of the exact stripe placed with latched "
     << "poses (mm). `predicted` is speed x worst latch delay (1 ms interrupt, 16 ms cycle).\n\n"
     << "| speed mm/s | mode | interpolation | latency ms | latched / pulses | flagged frames | "
        "rms | p95 | max | predicted |\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    csv << std::setprecision(6) << r.speed_mm_s << ',' << r.mode << ',' << (r.interpolate ? 1 : 0)
        << ',' << r.latency_ms << ',' << r.frames << ',' << r.frames_flagged << ',' << r.triggers
        << ',' << r.latched << ',' << r.points << ',' << r.rms_mm << ',' << r.p95_mm << ','
        << r.max_mm << ',' << r.predicted_mm << '\n';
    md << std::fixed << std::setprecision(3) << "| " << std::setprecision(0) << r.speed_mm_s
       << " | " << r.mode << " | " << (r.interpolate ? "yes" : "no") << " | "
       << std::setprecision(1) << r.latency_ms << " | " << r.latched << " / " << r.triggers << " | "
       << r.frames_flagged << " | " << std::setprecision(3);
    if (r.points == 0)
      md << "- | - | - | ";  // every frame flagged: nothing to measure
    else
      md << r.rms_mm << " | " << r.p95_mm << " | " << r.max_mm << " | ";
    md << r.predicted_mm << " |\n";
  }
  WriteText(dir / "sync_study.csv", csv.str());
  WriteText(dir / "sync_study.md", md.str());
}

void WritePlot(const std::vector<SyncStudyRow>& rows,
               const SyncStudyOptions& opt,
               const fs::path& png) {
  std::vector<plot::PlotSeries> series;
  for (auto mode : opt.modes)
    for (int variant = 0; variant < 3; ++variant) {
      plot::PlotSeries s;
      const bool interp = variant > 0;
      s.label = sync::LatchModeName(mode) + (variant == 0   ? " raw"
                                             : variant == 1 ? " interp."
                                                            : " interp.+lat.");
      for (const auto& r : rows)
        if (r.mode == sync::LatchModeName(mode) && r.interpolate == interp && r.points > 0 &&
            (variant != 1 || r.latency_ms == 0) && (variant != 2 || r.latency_ms > 0)) {
          s.x.push_back(r.speed_mm_s);
          s.y.push_back(r.rms_mm);
        }
      series.push_back(s);
    }
  plot::PlotSpec spec;
  spec.title = "Registration error from synchronisation";
  spec.x_label = "scan speed (mm/s)";
  spec.y_label = "RMS error (mm, log)";
  spec.log_y = true;
  plot::WriteLinePlot(series, spec, png);
}

}  // namespace

std::vector<SyncStudyRow> RunSyncStudy(const SceneConfig& c,
                                       const fs::path& dir,
                                       const SyncStudyOptions& opt) {
  fs::create_directories(dir);
  const RayCaster truth(c.workpiece);
  std::vector<SyncStudyRow> rows;
  for (double speed : opt.speeds_mm_s) StudySpeed(c, truth, speed, opt, dir, &rows);
  WriteTables(c, rows, dir);
  WritePlot(rows, opt, dir / "sync_study.png");
  return rows;
}

}  // namespace povscan::pipeline
