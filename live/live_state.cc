#include "live/live_state.h"

#include <algorithm>
#include <cstdio>

namespace povscan::live {

using Json = nlohmann::json;

LiveState::LiveState(size_t max_display_points)
    : max_display_(std::max<size_t>(2, max_display_points)),
      t0_(std::chrono::steady_clock::now()) {}

void LiveState::Changed() {
  ++version_;
  changed_.notify_all();
}

void LiveState::SetInfo(Json info) {
  std::lock_guard<std::mutex> lock(mutex_);
  info_ = std::move(info);
  Changed();
}

void LiveState::SetStatus(const std::string& status, const std::string& scan) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (status_ == "waiting" && status == "running") t0_ = std::chrono::steady_clock::now();
  status_ = status;
  if (!scan.empty()) scan_ = scan;
  Changed();
}

int LiveState::AddFrames(const std::vector<PathFrame>& frames) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int first = static_cast<int>(path_.size());
  path_.insert(path_.end(), frames.begin(), frames.end());
  frame_points_.resize(path_.size(), 0);
  ++path_version_;
  Changed();
  return first;
}

int LiveState::AddImages(const std::vector<ImageRef>& images) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int first = static_cast<int>(images_.size());
  images_.insert(images_.end(), images.begin(), images.end());
  Changed();
  return first;
}

void LiveState::CountRendered() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++rendered_;
  Changed();
}

void LiveState::AddPoints(const std::vector<web::PointRecord>& points, int frame) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& p : points) {
    if (seen_++ % stride_ != 0) continue;
    if (display_.size() >= max_display_) {
      // Keep every other point and double the stride: memory stays bounded, the cloud uniform.
      for (size_t i = 0; 2 * i < display_.size(); ++i) display_[i] = display_[2 * i];
      display_.resize((display_.size() + 1) / 2);
      stride_ *= 2;
      ++generation_;
      if ((seen_ - 1) % stride_ != 0) continue;
    }
    display_.push_back(p);
  }
  if (frame >= 0 && frame < static_cast<int>(frame_points_.size())) {
    frame_points_[frame] += static_cast<int>(points.size());
    current_frame_ = frame;
  }
  Changed();
}

void LiveState::SetImagesDone(int done) {
  std::lock_guard<std::mutex> lock(mutex_);
  images_done_ = done;
  Changed();
}

void LiveState::SetLatest(web::ImageProfile profile) {
  std::lock_guard<std::mutex> lock(mutex_);
  const int camera = profile.camera, id = profile.image;
  const auto old = latest_.find(camera);
  if (old != latest_.end()) profiles_.erase(old->second);
  latest_[camera] = id;
  profiles_[id] = std::move(profile);
  Changed();
}

void LiveState::SetProfiles(std::vector<web::ImageProfile> profiles,
                            std::vector<int> frame_points) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& p : profiles) {
    latest_[p.camera] = p.image;
    profiles_[p.image] = std::move(p);
  }
  frame_points_ = std::move(frame_points);
  frame_points_.resize(path_.size(), 0);
  Changed();
}

void LiveState::SetCoverage(const std::vector<planner::SurfaceSample>& samples, double step_mm) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (coverage_.size() != samples.size()) {
    coverage_ = samples;
  } else {
    for (size_t i = 0; i < samples.size(); ++i) coverage_[i].covered = samples[i].covered;
  }
  coverage_step_ = step_mm;
  size_t scannable = 0, covered = 0;
  for (const auto& s : coverage_) {
    scannable += s.scannable;
    covered += s.scannable && s.covered;
  }
  coverage_fraction_ = scannable ? double(covered) / scannable : 0;
  ++coverage_version_;
  Changed();
}

void LiveState::SetCoverageFile(const std::filesystem::path& png, double fraction) {
  std::lock_guard<std::mutex> lock(mutex_);
  coverage_file_ = png;
  coverage_.clear();
  coverage_fraction_ = fraction;
  ++coverage_version_;
  Changed();
}

void LiveState::AddNote(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (std::find(notes_.begin(), notes_.end(), text) != notes_.end()) return;
  notes_.push_back(text);
  Changed();
}

void LiveState::SetReportFile(const std::filesystem::path& file) {
  std::lock_guard<std::mutex> lock(mutex_);
  report_file_ = file;
  Changed();
}

void LiveState::WakeAll() {
  std::lock_guard<std::mutex> lock(mutex_);
  woken_ = true;
  changed_.notify_all();
}

Json LiveState::Info() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Json info = info_;
  info["frames"] = path_.size();
  info["images"] = images_.size();
  return info;
}

namespace {
Json FrameOf(const PathFrame& f, int global) {
  Json j = {{"global", global},
            {"index", f.index},
            {"scan", f.scan},
            {"pass", f.pass},
            {"time_s", f.time_s},
            {"p", f.p},
            {"R", f.R}};
  j["joints"] = f.joints ? Json(*f.joints) : Json(nullptr);
  return j;
}
}  // namespace

Json LiveState::StateJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Json s;
  s["status"] = status_;
  s["scan"] = scan_;
  s["version"] = version_;
  s["images_total"] = images_.size();
  s["images_done"] = images_done_;
  s["rendered"] = rendered_;
  s["points"] = seen_;
  s["display"] = {{"points", display_.size()}, {"generation", generation_}, {"stride", stride_}};
  s["frames"] = path_.size();
  s["path_version"] = path_version_;
  s["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  if (current_frame_ >= 0 && current_frame_ < static_cast<int>(path_.size()))
    s["frame"] = FrameOf(path_[current_frame_], current_frame_);
  Json latest = Json::array();
  for (const auto& [camera, id] : latest_)
    latest.push_back({{"camera", camera}, {"image", id}, {"frame", images_[id].frame}});
  s["latest"] = latest;
  if (!coverage_.empty() || !coverage_file_.empty())
    s["coverage"] = {{"fraction", coverage_fraction_},
                     {"version", coverage_version_},
                     {"live", !coverage_.empty()}};
  s["notes"] = notes_;
  s["report"] = !report_file_.empty();
  return s;
}

Json LiveState::PathJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Json frames = Json::array();
  for (const auto& f : path_) frames.push_back({f.p[0], f.p[1], f.p[2], f.pass});
  return {{"frames", frames}};
}

std::optional<Json> LiveState::FrameJson(int index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (index < 0 || index >= static_cast<int>(path_.size())) return std::nullopt;
  Json j = FrameOf(path_[index], index);
  Json ids = Json::array();
  for (size_t i = 0; i < images_.size(); ++i)
    if (images_[i].frame == index) ids.push_back(i);
  j["images"] = ids;
  j["points"] = index < static_cast<int>(frame_points_.size()) ? frame_points_[index] : 0;
  return j;
}

std::vector<web::PointRecord> LiveState::Points(size_t from,
                                                size_t max,
                                                size_t* total,
                                                uint64_t* generation) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (*generation != generation_) from = 0;
  *generation = generation_;
  *total = display_.size();
  if (from >= display_.size()) return {};
  const size_t n = std::min(max, display_.size() - from);
  return {display_.begin() + from, display_.begin() + from + n};
}

std::optional<ImageRef> LiveState::Image(int id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (id < 0 || id >= static_cast<int>(images_.size())) return std::nullopt;
  return images_[id];
}

std::optional<web::ImageProfile> LiveState::Profile(int id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = profiles_.find(id);
  if (it == profiles_.end()) return std::nullopt;
  return it->second;
}

std::optional<web::ImageProfile> LiveState::Latest(int camera) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = latest_.find(camera);
  if (it == latest_.end()) return std::nullopt;
  return profiles_.at(it->second);
}

std::vector<uint8_t> LiveState::CoveragePng() const {
  std::vector<planner::SurfaceSample> samples;
  double step = 0;
  uint64_t version = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (coverage_png_version_ == coverage_version_ && !coverage_png_.empty()) return coverage_png_;
    if (coverage_.empty()) {
      if (coverage_file_.empty()) return {};
    } else {
      samples = coverage_;
      step = coverage_step_;
    }
    version = coverage_version_;
  }
  std::vector<uint8_t> png;
  if (!samples.empty()) {
    png = planner::CoverageMapPng(samples, step);  // drawn outside the lock
  } else {
    std::error_code ec;
    const auto file = [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return coverage_file_;
    }();
    if (!std::filesystem::exists(file, ec)) return {};
    png.resize(std::filesystem::file_size(file, ec));
    if (FILE* f = std::fopen(file.string().c_str(), "rb")) {
      png.resize(std::fread(png.data(), 1, png.size(), f));
      std::fclose(f);
    } else {
      return {};
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  coverage_png_ = png;
  coverage_png_version_ = version;
  return png;
}

std::filesystem::path LiveState::ReportFile() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return report_file_;
}

uint64_t LiveState::WaitForChange(uint64_t version, std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return woken_ || version_ != version; });
  return version_;
}

uint64_t LiveState::Version() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return version_;
}

}  // namespace povscan::live
