#include "pipeline/dataset_job.h"

#include <optional>

#include "cloud/ply_points.h"
#include "core/error.h"
#include "dataset/truth_files.h"
#include "image_proc/sensor_model.h"
#include "pipeline/image_stream.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

namespace {

// Writes the dataset's files as the scan's events arrive.
class DatasetWriter : public ScanObserver {
 public:
  DatasetWriter(const SceneConfig& c, fs::path dir) : config_(c), dir_(std::move(dir)) {}

  // The plan has passed its checks: an earlier dataset in the folder stops being one until this
  // one is complete.
  void OnScanStarted(const ScanStartedEvent& e) override {
    fs::remove(dir_ / "dataset.yaml");
    const ScanSession& s = e.session;
    const bool sensor = !image_proc::IsIdeal(config_.sensor);
    for (size_t i = 0; i < s.images.size(); ++i) {
      const SessionImage& im = s.images[i];
      const CameraModel& cam = config_.probe.cameras.at(im.camera);
      dataset::ImageEntry d;
      d.image = static_cast<int>(i);
      d.frame = im.frame;
      d.camera = im.camera;
      d.render = im.file;
      if (sensor) d.digital = "sensor/" + fs::path(im.file).stem().string() + ".tif";
      d.width = cam.width;
      d.height = cam.height;
      d.first_row = im.first_row;
      d.last_row = im.last_row;
      d.noise_seed = sensor ? SensorImageSeed(static_cast<int>(i)) : 0;
      images_.push_back(d);
    }
    std::vector<dataset::FrameEntry> frames;
    for (const SessionFrame& f : s.frames)
      frames.push_back(
          {f.index, f.time_s, f.pass, f.table_deg, f.X_TP(), f.location_T, f.location_W});
    dataset::WriteImages(images_, dir_ / "images.csv");
    dataset::WriteFrames(frames, dir_ / "poses.csv");
    calib::WriteCalibration(dataset::TrueCalibration(config_.probe), dir_ / "calibration.yaml");
    manifest_.config = fs::absolute(config_.file).string();
    manifest_.extractor = image_proc::ExtractorName(s.used.extractor, s.used.extractor_plugin);
    manifest_.frames = static_cast<int>(frames.size());
    manifest_.images = static_cast<int>(images_.size());
    for (const auto& cam : config_.probe.cameras) manifest_.cameras.push_back(cam.name);
    manifest_.near_mm = config_.probe.near_mm;
    manifest_.far_mm = config_.probe.far_mm;
    manifest_.sensor_model = sensor;
    manifest_.bit_depth = sensor ? config_.sensor.bit_depth : 16;
    manifest_.sensor_seed = sensor ? config_.sensor.seed : 0;
    frames_ = std::move(frames);
    truth_.emplace(dir_);
    profiles_.emplace(dir_ / "extractor_profiles.csv");
    profiles_->Write(dataset::kProfileFileHeader);
  }

  void OnProfileExtracted(const ProfileExtractedEvent& e) override {
    const dataset::ImageEntry& im = images_.at(e.image);
    truth_->Append(im, e.truth, e.ghosts, config_.probe, frames_.at(im.frame).X_WP);
    profiles_->Write(dataset::ProfileFileRows(e.image, e.profile));
    columns_ += im.width;
    for (const auto& column : e.truth) crossings_ += column.size();
    for (const auto& column : e.ghosts) ghosts_ += column.size();
  }

  void OnDone(const DoneEvent&) override {
    truth_->Close();
    profiles_->Close();
    manifest_.columns = columns_;
    manifest_.crossings = crossings_;
    manifest_.ghosts = ghosts_;
    dataset::WriteManifest(manifest_, dir_ / "dataset.yaml");
  }

  const dataset::Manifest& manifest() const { return manifest_; }
  size_t columns() const { return columns_; }
  size_t crossings() const { return crossings_; }
  size_t ghosts() const { return ghosts_; }

 private:
  const SceneConfig& config_;
  fs::path dir_;
  std::vector<dataset::ImageEntry> images_;
  std::vector<dataset::FrameEntry> frames_;
  dataset::Manifest manifest_;
  std::optional<dataset::TruthWriter> truth_;
  std::optional<StagedFile> profiles_;
  size_t columns_{0}, crossings_{0}, ghosts_{0};
};

}  // namespace

DatasetSummary RunDataset(const SceneConfig& c, const fs::path& dir, const ScanOptions& options) {
  POVSCAN_THROW_UNLESS(options.ground_truth, "--no-truth", "a dataset is its ground truth");
  POVSCAN_THROW_UNLESS(!options.calibration,
                       "--calibration",
                       "a dataset carries the true calibration; score an estimate's output "
                       "against it instead");
  POVSCAN_THROW_UNLESS(!options.sync_tcp, "--sync", "a dataset's frames take the planned poses");
  POVSCAN_THROW_UNLESS(c.scan.pattern != robot::ScanPattern::kAdaptive,
                       Str(c.file.string(), " key 'scan.pattern'"),
                       "a dataset is rendered from a raster or spiral scan, not adaptive");
  DatasetWriter writer(c, dir);
  ScanOptions o = options;
  // A dataset records the extractor's own stripe (extractor_profiles.csv, which benchmark and
  // score compare with the extractor re-run on its images): no robust filtering unless asked.
  if (!o.robust) o.robust = false;
  o.observers.push_back(&writer);
  DatasetSummary s;
  s.scan = RunScan(c, dir, o);
  s.manifest = writer.manifest();
  s.columns = writer.columns();
  s.crossings = writer.crossings();
  s.ghosts = writer.ghosts();
  return s;
}

dataset::ProfileScore ScoreProfileFile(const fs::path& dir,
                                       const fs::path& profiles,
                                       const fs::path& out) {
  const dataset::DatasetTruth truth = dataset::OpenDataset(dir);
  const auto s = dataset::ScoreProfiles(dataset::ReadProfileFile(profiles, truth.images), truth);
  dataset::WriteProfileScore(s, profiles, out);
  return s;
}

dataset::CloudScore ScoreCloudFile(const fs::path& dir,
                                   const fs::path& ply,
                                   const fs::path& out,
                                   const dataset::CloudScoreParams& params) {
  const dataset::DatasetTruth truth = dataset::OpenDataset(dir);
  const auto s = dataset::ScoreCloud(cloud::ReadPlyPoints(ply), truth, params);
  dataset::WriteCloudScore(s, ply, out);
  return s;
}

}  // namespace povscan::pipeline
