#include "pipeline/scan_report.h"

#include <unistd.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "image_proc/sensor_model.h"
#include "pipeline/files.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

void WriteJson(const Json& json, const fs::path& file) {
  WriteFileAtomically(file, json.dump(2) + "\n");
}

Json GroundTruthJson(const cloud::ErrorStats& e) {
  return {{"rms_mm", e.rms_mm},
          {"mean_mm", e.mean_mm},
          {"p95_mm", e.p95_mm},
          {"max_mm", e.max_mm},
          {"outliers", e.outliers},
          {"outlier_threshold_mm", e.outlier_threshold_mm},
          {"no_surface", e.no_surface}};
}

Json CoverageJson(const planner::CoverageResult& r, const planner::CoverageParams& p) {
  return {{"fraction", r.Fraction()},
          {"samples", r.samples},
          {"scannable", r.scannable},
          {"covered", r.covered},
          {"covered_unscannable", r.covered_unscannable},
          {"tolerance_mm", p.tolerance_mm},
          {"sample_step_mm", p.sample_step_mm}};
}

Json StripeJson(const cloud::StripeComparison& s) {
  Json flags = Json::object();
  for (int f = 0; f < 5; ++f)
    flags[cloud::TruthFlagName(static_cast<cloud::TruthFlag>(f))] = s.by_flag[f];
  return {{"truth_valid_columns", s.truth_valid},
          {"truth_unmeasurable_columns", s.truth_unmeasurable},
          {"detected", s.detected},
          {"matched", s.matched},
          {"false_detections", s.false_detections},
          {"wrong", s.wrong},
          {"missed", s.missed},
          {"ghost_columns", s.ghost_columns},
          {"ghost_detections", s.ghost_detections},
          {"rms_px", s.RmsPx()},
          {"bias_px", s.BiasPx()},
          {"truth_crossings", flags}};
}

namespace {
// A ratio that may be undefined (NaN) as JSON: null then.
Json NumberOrNull(double v) { return std::isnan(v) ? Json(nullptr) : Json(v); }
}  // namespace

// The robust reconstruction's rejections by reason; with the truth, each judged: a true outlier
// removed or a good point lost, and the filter's precision and recall.
Json RobustJson(const cloud::RejectionStats& r, bool judged) {
  Json reasons = Json::object();
  for (int i = 1; i < image_proc::kRejectReasons; ++i) {
    const auto reason = static_cast<image_proc::RejectReason>(i);
    Json j = {{"points", r.rejected[i]}};
    if (judged) {
      j["true_outliers"] = r.right[i];
      j["good_lost"] = r.rejected[i] - r.right[i];
    }
    reasons[image_proc::RejectReasonName(reason)] = j;
  }
  Json j = {{"enabled", true},
            {"rejected", r.Rejected()},
            {"by_reason", reasons},
            {"reselected", r.reselected}};
  if (judged) {
    j["true_outliers_removed"] = r.Right();
    j["good_points_lost"] = r.judged - r.Right();
    j["outliers_kept"] = r.kept_outliers;
    j["precision"] = NumberOrNull(r.Precision());
    j["recall"] = NumberOrNull(r.Recall());
    j["outlier_threshold_mm"] = cloud::ErrorStats{}.outlier_threshold_mm;
  }
  return j;
}

Json FreeSpaceJson(const cloud::FreeSpaceStats& st) {
  Json j = {{"ran", st.ran}, {"checked", st.checked}, {"rejected", st.rejected}};
  if (st.judged) {
    j["true_outliers_removed"] = st.right;
    j["good_points_lost"] = st.rejected - st.right;
    j["outliers_before"] = st.outliers;
    j["precision"] = NumberOrNull(st.Precision());
    j["recall"] = NumberOrNull(st.Recall());
    j["outlier_threshold_mm"] = cloud::ErrorStats{}.outlier_threshold_mm;
  }
  return j;
}

Json SettingsJson(const std::vector<SettingUse>& settings) {
  Json j = Json::array();
  for (const auto& u : settings) {
    Json s = {{"key", u.key}, {"given", u.given}, {"used", u.used}};
    if (!u.note.empty()) s["note"] = u.note;
    j.push_back(s);
  }
  return j;
}

CloudWriter::CloudWriter(fs::path file) : file_(std::move(file)) {}

void CloudWriter::OnPointsAdded(const PointsAddedEvent& e) {
  if (!ply_) ply_ = std::make_unique<cloud::PlyWriter>(file_);
  ply_->Append(e.points);
}

void CloudWriter::OnDone(const DoneEvent&) {
  if (!ply_) ply_ = std::make_unique<cloud::PlyWriter>(file_);  // a scan without any image
  ply_->Close();
  ply_.reset();
}

RejectedWriter::RejectedWriter(fs::path file) : file_(std::move(file)) {}

void RejectedWriter::OnPointsAdded(const PointsAddedEvent& e) {
  if (!ply_) ply_ = std::make_unique<cloud::PlyWriter>(file_, true);
  if (!e.rejected) return;
  const auto& r = *e.rejected;
  std::vector<float> errors(r.points.size(), std::numeric_limits<float>::quiet_NaN());
  for (size_t k = 0; k < r.errors.size(); ++k) errors[k] = static_cast<float>(r.errors[k]);
  ply_->AppendRejected(r.points, r.reasons, errors);
}

void RejectedWriter::OnDone(const DoneEvent&) {
  if (!ply_) ply_ = std::make_unique<cloud::PlyWriter>(file_, true);
  ply_->Close();
  ply_.reset();
}

ProfileWriter::ProfileWriter(fs::path file) : file_(std::move(file)) {}

void ProfileWriter::OnProfileExtracted(const ProfileExtractedEvent& e) {
  if (!csv_) csv_ = std::make_unique<cloud::ProfileCsvWriter>(file_);
  csv_->Append(e.info.frame, e.info.camera, e.profile, e.truth);
}

void ProfileWriter::OnDone(const DoneEvent&) {
  if (!csv_) csv_ = std::make_unique<cloud::ProfileCsvWriter>(file_);
  csv_->Close();
  csv_.reset();
}

PointErrorFile::PointErrorFile(fs::path file) : file_(std::move(file)) {}

void PointErrorFile::OnScanStarted(const ScanStartedEvent& e) {
  out_.reset();
  if (e.session.used.ground_truth) {
    out_ = std::make_unique<cloud::PointErrorWriter>(file_);
  } else {
    std::error_code ec;
    fs::remove(file_, ec);  // a stale file from an earlier run would not match the cloud
  }
}

void PointErrorFile::OnPointsAdded(const PointsAddedEvent& e) {
  if (out_) out_->Append(e.errors);
}

void PointErrorFile::OnDone(const DoneEvent&) {
  if (out_) out_->Close();
  out_.reset();
}

void CloudCollector::OnScanStarted(const ScanStartedEvent& e) {
  cloud_.clear();
  poses_.clear();
  for (const auto& f : e.session.frames) poses_.push_back(f.X_TP());
}

void CloudCollector::OnPointsAdded(const PointsAddedEvent& e) {
  cloud_.insert(cloud_.end(), e.points.begin(), e.points.end());
}

ReportWriter::ReportWriter(const SceneConfig& config, fs::path dir)
    : config_(config), dir_(std::move(dir)) {}

void ReportWriter::OnScanStarted(const ScanStartedEvent& e) {
  notes_ = e.session.notes;
  if (!e.session.used.ground_truth) return;
  outliers_.open(dir_ / "outliers.csv");
  POVSCAN_THROW_UNLESS(outliers_.good(), (dir_ / "outliers.csv").string(), "cannot write file");
  outliers_ << "frame,camera,column,row,intensity,x_mm,y_mm,z_mm,error_mm\n"
            << std::setprecision(10);
}

void ReportWriter::OnPointsAdded(const PointsAddedEvent& e) {
  if (!outliers_.is_open()) return;
  const double threshold = cloud::ErrorStats{}.outlier_threshold_mm;
  // Every outlier, for looking into: where it came from and how far off it is.
  for (size_t i = 0; i < e.points.size(); ++i) {
    if (std::abs(e.errors[i]) <= threshold) continue;
    const auto& q = e.points[i];
    outliers_ << q.frame << ',' << int(q.camera) << ',' << q.column << ',' << q.row << ','
              << q.intensity << ',' << q.p_W.x() << ',' << q.p_W.y() << ',' << q.p_W.z() << ','
              << e.errors[i] << '\n';
  }
}

void ReportWriter::OnNote(const NoteEvent& e) {
  if (std::find(notes_.begin(), notes_.end(), e.text) == notes_.end()) notes_.push_back(e.text);
}

void ReportWriter::OnDone(const DoneEvent& e) {
  const ScanSession& s = e.session;
  const ScanTotals& t = e.totals;
  ReconstructSummary& r = summary_;
  r.frames = static_cast<int>(s.frames.size());
  r.images = static_cast<int>(s.images.size());
  r.points = t.points;
  r.points_per_camera = t.points_per_camera;
  r.points_per_camera.resize(s.window.rows.size(), 0);
  r.render_seconds = s.render.wall_s;
  r.reconstruct_seconds = e.reconstruct_seconds;
  wall_seconds_ = e.wall_seconds;
  r.extractor = image_proc::ExtractorName(s.used.extractor, s.used.extractor_plugin);
  r.poses = s.used.poses;
  r.frames_flagged = t.frames_flagged;
  r.notes = notes_;
  if (s.used.ground_truth) {
    r.errors = cloud::SummarizeErrors(t.errors);
    std::vector<double> off;
    for (size_t i = 0; i < t.errors.size(); ++i)
      if (i >= t.at_edge.size() || !t.at_edge[i]) off.push_back(t.errors[i]);
    r.off_edges = cloud::SummarizeErrors(off);
    r.edge_points = t.errors.size() - off.size();
    r.stripe = t.stripe;
    if (outliers_.is_open()) {
      outliers_.close();
      POVSCAN_THROW_UNLESS(
          !outliers_.fail(), (dir_ / "outliers.csv").string(), "cannot write file (disk full?)");
    }
  }
  if (t.robust) r.rejection = t.rejection;
  if (t.coverage) {
    r.coverage = t.coverage->Result();
    if (!t.coverage->samples().empty())
      planner::WriteCoverageMap(
          t.coverage->samples(), config_.coverage.sample_step_mm, dir_ / "coverage.png");
  }
  WriteJson(Report(s), dir_ / "report.json");
}

namespace {

Json SyncJson(const SyncFigures& y) {
  return {{"mode", sync::LatchModeName(y.mode)},
          {"interpolate", y.interpolate},
          {"triggers", y.triggers},
          {"latched", y.latched},
          {"overflows", y.overflows},
          {"packets", y.packets},
          {"gaps", y.gaps},
          {"frames_flagged", y.frames_flagged},
          {"fin", y.fin}};
}

// The plan's figures and the window of interest.
Json PlanJson(const ScanSession& s) {
  Json rows = Json::array();
  for (const auto& w : s.window.rows) rows.push_back({w[0], w[1]});
  return {{"frame_rate_hz", s.frame_rate_hz},
          {"max_frame_rate_hz", s.window.max_frame_rate_hz},
          {"passes", s.passes},
          {"path_length_mm", s.path_length_mm},
          {"scan_time_s", s.scan_time_s},
          {"line_width_mm", s.line_width_mm},
          {"rendered", s.render.rendered},
          {"reused", s.render.reused},
          {"render_processes", s.render.processes},
          {"povray_cpu_utilisation", s.render.utilisation},
          {"window_rows", rows}};
}

}  // namespace

Json ReportWriter::Report(const ScanSession& s) const {
  const ReconstructSummary& r = summary_;
  Json report;
  report["config"] = s.config.string();
  report["frames"] = r.frames;
  report["images"] = r.images;
  report["points"] = r.points;
  report["points_per_camera"] = r.points_per_camera;
  report["extractor"] = r.extractor;
  report["sensor"] = image_proc::IsIdeal(config_.sensor) ? "ideal" : "model (see sensor/*.tif)";
  report["poses"] = NameOf(PoseSourceNames(), r.poses);
  report["settings"] = SettingsJson(s.settings);
  if (s.robot) report["robot"] = *s.robot;
  report["clearance"] = s.clearance;
  report["clearance"]["arm_checked"] = s.arm_checked;
  if (s.sync && s.used.poses == PoseSource::kLatched) report["sync"] = SyncJson(*s.sync);
  report["render_seconds"] = r.render_seconds;
  report["reconstruct_seconds"] = r.reconstruct_seconds;
  report["wall_seconds"] = wall_seconds_;
  report["frames_per_second"] = r.frames / std::max(1e-9, wall_seconds_);
  report["render"] = {
      {"wall_s", s.render.wall_s},
      {"cpu_s", s.render.cpu_s},
      {"floor_s", s.render.floor_s},
      {"images_per_s", s.render.rendered > 0 ? s.render.rendered / s.render.wall_s : 0.0},
      {"rendered", s.render.rendered},
      {"reused", s.render.reused},
      {"processes", s.render.processes},
      {"povray_cpu_utilisation", s.render.utilisation}};
  report["scan"] = PlanJson(s);
  report["notes"] = r.notes;
  report["robust"] =
      r.rejection ? RobustJson(*r.rejection, s.used.ground_truth) : Json{{"enabled", false}};
  if (s.used.ground_truth) {
    report["ground_truth"] = GroundTruthJson(r.errors);
    Json off = GroundTruthJson(r.off_edges);
    off["edge_points"] = r.edge_points;
    off["edge_jump_mm"] = cloud::kDepthEdgeJumpMm;
    report["ground_truth"]["off_edges"] = off;
    report["stripe"] = StripeJson(r.stripe);
    if (r.coverage) report["coverage"] = CoverageJson(*r.coverage, config_.coverage);
  }
  return report;
}

ProgressBar::ProgressBar(std::string label, bool show_notes)
    : label_(std::move(label)), show_notes_(show_notes), tty_(isatty(2)) {
  t0_ = std::chrono::steady_clock::now();
}

void ProgressBar::OnScanStarted(const ScanStartedEvent& e) {
  total_ = static_cast<int>(e.session.images.size());
  rendered_ = processed_ = 0;
  last_pct_ = -100;
  t0_ = std::chrono::steady_clock::now();
}

void ProgressBar::OnImageRendered(const ImageRenderedEvent&) {
  ++rendered_;
  Draw(rendered_, total_, Str(" rendered, ", processed_, " extracted"));
}

void ProgressBar::OnPointsAdded(const PointsAddedEvent& e) {
  ++processed_;
  Draw(std::max(rendered_, processed_),
       total_,
       Str(" rendered, ", processed_, " extracted, ", e.totals.points, " points"));
}

void ProgressBar::OnNote(const NoteEvent& e) {
  if (show_notes_) std::cerr << "note: " << e.text << "\n";
}

void ProgressBar::OnDone(const DoneEvent&) {
  if (tty_ && last_pct_ >= 0) std::cerr << "\n";
  last_pct_ = -100;
}

void ProgressBar::Draw(int done, int total, const std::string& suffix) {
  if (total <= 0) return;
  const int pct = 100 * done / total;
  if (!tty_ && pct < last_pct_ + 10 && done != total) return;
  if (!tty_ && pct == last_pct_) return;
  last_pct_ = pct;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  constexpr int kWidth = 30;
  const int filled = kWidth * done / total;
  std::ostringstream line;
  line << (tty_ ? "\r" : "") << label_ << " [" << std::string(filled, '#')
       << std::string(kWidth - filled, '.') << "] " << done << "/" << total << suffix << "  "
       << std::fixed << std::setprecision(1) << s << " s" << (tty_ ? "\x1b[K" : "\n");
  std::cerr << line.str();
  std::cerr.flush();
}

}  // namespace povscan::pipeline
