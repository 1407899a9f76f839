#pragma once
// The observers every scan folder gets: the cloud writer (DIR/cloud.ply, streamed), the profile
// and point-error writers (DIR/profiles.csv, DIR/point_errors.f32, streamed), the report writer
// (DIR/outliers.csv streamed, DIR/report.json and DIR/coverage.png at the end), the in-memory
// collector the adaptive planner reads its passes from, and the progress bar; plus the JSON blocks
// the reports share.

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cloud/free_space.h"
#include "cloud/ply_io.h"
#include "cloud/scan_files.h"
#include "pipeline/scan_events.h"
#include "pipeline/scan_job.h"

namespace povscan::pipeline {

/// Reports' JSON: keys keep the order they are set in.
using Json = nlohmann::ordered_json;

/// Writes `json` (indented) to `file`, atomically. Throws Error naming the file.
void WriteJson(const Json& json, const std::filesystem::path& file);

/// The `ground_truth` block of a report: the point errors against the true surface.
Json GroundTruthJson(const cloud::ErrorStats& errors);
/// The `coverage` block of a report.
Json CoverageJson(const planner::CoverageResult& result, const planner::CoverageParams& params);
/// The `stripe` block: the stripe-level comparison against the truth.
Json StripeJson(const cloud::StripeComparison& stripe);
/// The `free_space` block of an adaptive report: the check's counts; with the truth, its
/// precision and recall.
Json FreeSpaceJson(const cloud::FreeSpaceStats& stats);
/// The `settings` block: given against used.
Json SettingsJson(const std::vector<SettingUse>& settings);

/// Writes the scan's points to DIR/cloud.ply as they arrive (cloud::PlyWriter).
class CloudWriter : public ScanObserver {
 public:
  /// The cloud goes to `file`.
  explicit CloudWriter(std::filesystem::path file);
  void OnPointsAdded(const PointsAddedEvent& e) override;
  void OnDone(const DoneEvent& e) override;

 private:
  std::filesystem::path file_;
  std::unique_ptr<cloud::PlyWriter> ply_;
};

/// Writes DIR/rejected.ply as points arrive: the robust reconstruction's rejected points, each with
/// its reason (image_proc::RejectReason) and error against the truth (cloud/ply_io.h).
class RejectedWriter : public ScanObserver {
 public:
  /// The points go to `file`.
  explicit RejectedWriter(std::filesystem::path file);
  void OnPointsAdded(const PointsAddedEvent& e) override;
  void OnDone(const DoneEvent& e) override;

 private:
  std::filesystem::path file_;
  std::unique_ptr<cloud::PlyWriter> ply_;
};

/// Writes DIR/profiles.csv (cloud/scan_files.h) as profiles are extracted: every column of every
/// image, with its truth.
class ProfileWriter : public ScanObserver {
 public:
  /// The profiles go to `file`.
  explicit ProfileWriter(std::filesystem::path file);
  void OnProfileExtracted(const ProfileExtractedEvent& e) override;
  void OnDone(const DoneEvent& e) override;

 private:
  std::filesystem::path file_;
  std::unique_ptr<cloud::ProfileCsvWriter> csv_;
};

/// Writes DIR/point_errors.f32 (cloud/scan_files.h) as points arrive, when the scan compares
/// with the truth: one float per point of cloud.ply, in its order.
class PointErrorFile : public ScanObserver {
 public:
  /// The errors go to `file`.
  explicit PointErrorFile(std::filesystem::path file);
  void OnScanStarted(const ScanStartedEvent& e) override;
  void OnPointsAdded(const PointsAddedEvent& e) override;
  void OnDone(const DoneEvent& e) override;

 private:
  std::filesystem::path file_;
  std::unique_ptr<cloud::PointErrorWriter> out_;
};

/// Keeps the scan's points (and each frame's true pose) in memory.
class CloudCollector : public ScanObserver {
 public:
  void OnScanStarted(const ScanStartedEvent& e) override;
  void OnPointsAdded(const PointsAddedEvent& e) override;
  /// The points so far, in cloud order.
  const cloud::PointCloud& cloud() const { return cloud_; }
  /// X_TP of every frame.
  const std::vector<RigidTransform>& poses() const { return poses_; }

 private:
  cloud::PointCloud cloud_;
  std::vector<RigidTransform> poses_;
};

/// Writes DIR/outliers.csv as points arrive, and DIR/report.json and DIR/coverage.png when the
/// scan is done; its summary is the scan's ReconstructSummary.
class ReportWriter : public ScanObserver {
 public:
  /// For a scan of `config` into `dir`; `settings` are the given/used pairs to report.
  ReportWriter(const SceneConfig& config, std::filesystem::path dir);
  void OnScanStarted(const ScanStartedEvent& e) override;
  void OnPointsAdded(const PointsAddedEvent& e) override;
  void OnNote(const NoteEvent& e) override;
  void OnDone(const DoneEvent& e) override;
  /// The figures, complete after OnDone.
  const ReconstructSummary& summary() const { return summary_; }

 private:
  Json Report(const ScanSession& session) const;
  const SceneConfig& config_;
  std::filesystem::path dir_;
  std::ofstream outliers_;
  std::vector<std::string> notes_;
  double wall_seconds_{0};
  ReconstructSummary summary_;
};

/// A progress bar on stderr (one line; redrawn in place on a terminal, every 10 % otherwise),
/// and the notes.
class ProgressBar : public ScanObserver {
 public:
  /// `label` starts the line; `show_notes` prints NoteEvents as "note: ..." lines.
  explicit ProgressBar(std::string label, bool show_notes = true);
  void OnScanStarted(const ScanStartedEvent& e) override;
  void OnImageRendered(const ImageRenderedEvent& e) override;
  void OnPointsAdded(const PointsAddedEvent& e) override;
  void OnNote(const NoteEvent& e) override;
  void OnDone(const DoneEvent& e) override;
  /// Draws `done` of `total` with a suffix; used for the render-only job too.
  void Draw(int done, int total, const std::string& suffix);

 private:
  std::string label_;
  bool show_notes_, tty_;
  int total_{0}, rendered_{0}, processed_{0}, last_pct_{-100};
  std::chrono::steady_clock::time_point t0_;
};

}  // namespace povscan::pipeline
