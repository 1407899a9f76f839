#include "live/live_observer.h"

#include "pipeline/html_report.h"

namespace povscan::live {

namespace {
constexpr auto kCoveragePeriod = std::chrono::milliseconds(500);
}  // namespace

LiveObserver::LiveObserver(LiveState* state, double coverage_step_mm)
    : state_(state), coverage_step_(coverage_step_mm) {}

void LiveObserver::OnScanStarted(const pipeline::ScanStartedEvent& e) {
  FlushFrames();
  scan_ = e.name;
  const nlohmann::json info = state_->Info();
  frame_offset_ = info.value("frames", 0);
  std::vector<ImageRef> images;
  for (const auto& im : e.session.images)
    images.push_back({pipeline::ExtractorImage(e.dir, im),
                      frame_offset_ + im.frame,
                      im.camera,
                      im.first_row,
                      im.last_row});
  image_offset_ = state_->AddImages(images);
  state_->SetStatus("running", scan_);
}

PathFrame PathFrameOf(const pipeline::SessionFrame& frame,
                      const std::string& scan,
                      const std::array<double, 6>* joints) {
  const RigidTransform X = frame.X_TP();
  PathFrame f;
  for (int i = 0; i < 3; ++i) f.p[i] = static_cast<float>(X.translation()[i]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) f.R[3 * r + c] = static_cast<float>(X.linear()(r, c));
  f.pass = frame.pass;
  f.time_s = frame.time_s;
  f.index = frame.index;
  f.scan = scan;
  if (joints) f.joints = *joints;
  return f;
}

void LiveObserver::OnFramePlanned(const pipeline::FramePlannedEvent& e) {
  pending_frames_.push_back(PathFrameOf(e.frame, scan_, e.joints));
}

void LiveObserver::FlushFrames() {
  if (pending_frames_.empty()) return;
  state_->AddFrames(pending_frames_);
  pending_frames_.clear();
}

void LiveObserver::OnImageRendered(const pipeline::ImageRenderedEvent&) {
  FlushFrames();
  state_->CountRendered();
}

void LiveObserver::OnProfileExtracted(const pipeline::ProfileExtractedEvent& e) {
  FlushFrames();
  web::ImageProfile p = web::ProfileOf(e.profile, e.truth);
  p.image = image_offset_ + e.image;
  p.frame = frame_offset_ + e.info.frame;
  p.camera = e.info.camera;
  p.first_row = e.info.first_row;
  p.last_row = e.info.last_row;
  state_->SetLatest(std::move(p));
}

void LiveObserver::OnPointsAdded(const pipeline::PointsAddedEvent& e) {
  std::vector<web::PointRecord> records;
  web::AppendRecords(e.points, e.errors, static_cast<uint32_t>(frame_offset_), &records);
  state_->AddPoints(records, frame_offset_ + e.frame);
  state_->SetImagesDone(++images_done_);
  const auto now = std::chrono::steady_clock::now();
  if (e.totals.coverage && now - last_coverage_ >= kCoveragePeriod) {
    last_coverage_ = now;
    state_->SetCoverage(e.totals.coverage->samples(), coverage_step_);
  }
}

void LiveObserver::OnNote(const pipeline::NoteEvent& e) { state_->AddNote(e.text); }

void LiveObserver::OnDone(const pipeline::DoneEvent& e) {
  FlushFrames();
  if (e.totals.coverage) state_->SetCoverage(e.totals.coverage->samples(), coverage_step_);
}

}  // namespace povscan::live
