#include "pipeline/image_stream.h"

#include "cloud/cross_selection.h"
#include "cloud/laser_shadow.h"
#include "cloud/triangulation.h"
#include "cloud/two_camera.h"
#include "cloud/view_error.h"
#include "core/error.h"
#include "image_proc/image_file.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_quality.h"
#include "pipeline/calibrate_job.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

image_proc::ExtractorParams ExtractorFor(const SceneConfig& c, image_proc::ExtractorMethod m) {
  image_proc::ExtractorParams ep = c.extractor;
  ep.method = m;
  // A dark level and ambient light: estimate the background unless the scene sets one.
  if (!image_proc::IsIdeal(c.sensor) && !c.extractor.background) ep.background = -1;
  return ep;
}

namespace {

// The image's profile against its truth, its detections of expected ghosts named.
cloud::StripeComparison Compare(const ImageResult& r) {
  return cloud::CompareStripe(r.profile, r.truth, 2.0, r.ghosts.empty() ? nullptr : &r.ghosts);
}

// The render of `info`, checked against the sensor it claims to come from.
cv::Mat ReadRender(const fs::path& file, const CameraModel& cam) {
  POVSCAN_THROW_UNLESS(fs::exists(file), file.string(), "image missing; rerun render");
  const cv::Mat raw = image_proc::ReadImageFile(file);
  POVSCAN_THROW_UNLESS(
      !raw.empty(), file.string(), "image unreadable (truncated or not a PNG); rerun render");
  POVSCAN_THROW_UNLESS(raw.cols == cam.width && raw.rows == cam.height,
                       file.string(),
                       "image is ",
                       raw.cols,
                       " x ",
                       raw.rows,
                       " px but camera '",
                       cam.name,
                       "' is ",
                       cam.width,
                       " x ",
                       cam.height,
                       "; rerun render");
  POVSCAN_THROW_UNLESS(raw.type() == CV_16UC1 || raw.type() == CV_8UC1,
                       file.string(),
                       "image is not a single-channel 8- or 16-bit render; rerun render");
  return raw;
}

}  // namespace

ImageContext MakeImageContext(const SceneConfig& config,
                              const ScanSession& session,
                              const fs::path& dir,
                              const RayCaster* truth) {
  ImageContext ctx;
  ctx.config = &config;
  ctx.session = &session;
  ctx.dir = dir;
  ctx.extractor = ExtractorFor(config, session.used.extractor);
  ctx.extractor.plugin = session.used.extractor_plugin;  // with kPlugin, the library it names
  ctx.sensor_model = !image_proc::IsIdeal(config.sensor);
  ctx.robust = session.used.robust ? &config.robust : nullptr;
  ctx.truth = session.used.ground_truth ? truth : nullptr;
  for (const auto& f : session.frames) ctx.true_poses.push_back(f.X_TP());
  ctx.probe = session.used.calibration.empty() ? config.probe
                                               : CalibratedProbe(config, session.used.calibration);
  if (ctx.robust && ctx.robust->quality.max_foreshortening > 0)
    for (int cam = 0; cam < static_cast<int>(ctx.probe.cameras.size()); ++cam)
      ctx.widths.push_back({cloud::FaceOnStripeSigmaImage(ctx.probe, cam),
                            ctx.sensor_model ? config.sensor.psf_sigma_px : 0.0});
  return ctx;
}

namespace {

// The stripe of image `info` through the robust reconstruction: each column's candidates checked
// and one selected; every candidate not kept is triangulated into `rejected` with its reason.
image_proc::StripeProfile RobustStripe(const ImageContext& ctx,
                                       const cv::Mat& f,
                                       const SessionImage& info,
                                       const std::string& name,
                                       cloud::RejectedPoints* rejected,
                                       cloud::PassedOver* passed_over) {
  const auto& q = ctx.robust->quality;
  const image_proc::StripeWidthReference* width =
      ctx.widths.empty() ? nullptr : &ctx.widths.at(info.camera);
  auto cands = image_proc::ExtractCandidates(
      f, ctx.extractor, q, info.first_row, info.last_row, name, width);
  image_proc::StripeProfile profile = image_proc::SelectCandidates(&cands, q);
  *passed_over = image_proc::PassedOverCandidates(cands, q);
  const ScanSession& s = *ctx.session;
  if (!s.Usable(info.frame)) return profile;
  const RigidTransform X_WP = s.UsedPose(info.frame);
  for (size_t u = 0; u < cands.size(); ++u)
    for (const auto& c : cands[u]) {
      if (c.reason == image_proc::RejectReason::kKept) continue;
      const auto p =
          cloud::MakePoint(ctx.probe, info.camera, X_WP, info.frame, static_cast<int>(u), c.sample);
      if (p) rejected->Add(*p, c.reason);
    }
  return profile;
}

}  // namespace

ImageResult ProcessImage(const ImageContext& ctx, int i) {
  const ScanSession& s = *ctx.session;
  const SceneConfig& c = *ctx.config;
  const SessionImage& info = s.images.at(i);
  ImageResult r;
  r.image = i;
  const fs::path file = ctx.dir / info.file;
  cv::Mat f = image_proc::ToFloatImage(ReadRender(file, c.probe.cameras.at(info.camera)));
  if (ctx.sensor_model) {
    // The sensor model, seeded per image; the digital image is kept with its bit depth.
    const cv::Mat dn = image_proc::ApplySensor(f, c.sensor, SensorImageSeed(i));
    image_proc::WriteDigitalImage(
        dn, c.sensor.bit_depth, ctx.dir / "sensor" / (file.stem().string() + ".tif"));
    f = image_proc::NormalizeDigital(dn, c.sensor.bit_depth);
  }
  r.profile = ctx.robust ? RobustStripe(ctx, f, info, file.string(), &r.rejected, &r.passed_over)
                         : image_proc::ExtractStripe(
                               f, ctx.extractor, info.first_row, info.last_row, file.string());
  if (ctx.keep_pixels) r.pixels = f;
  if (s.Usable(info.frame))
    cloud::AddProfile(
        ctx.probe, info.camera, s.UsedPose(info.frame), info.frame, r.profile, &r.points);
  if (ctx.truth) {
    const RigidTransform X_TP = s.frames[info.frame].X_TP();
    r.truth =
        cloud::TrueStripe(c.probe, info.camera, X_TP, *ctx.truth, info.first_row, info.last_row);
    if (c.workpiece.Reflects())
      r.ghosts = cloud::ExpectedGhosts(
          c.probe, info.camera, X_TP, c.workpiece, *ctx.truth, info.first_row, info.last_row);
    r.comparison = Compare(r);
    r.errors = cloud::PointErrors(r.points, c.probe, ctx.true_poses, *ctx.truth);
    if (ctx.robust)
      r.rejected.errors =
          cloud::PointErrors(r.rejected.points, c.probe, ctx.true_poses, *ctx.truth);
  }
  return r;
}

ImageStream::ImageStream(const ImageContext& ctx,
                         ScanEvents* events,
                         ScanTotals* totals,
                         int threads)
    : ctx_(ctx), events_(events), totals_(totals) {
  free_space_ = ctx.robust && ctx.robust->free_space.enabled;
  if (free_space_) {
    const ScanSession& s = *ctx.session;
    std::vector<int> pass;
    std::vector<bool> usable;
    for (int f = 0; f < static_cast<int>(s.frames.size()); ++f) {
      X_used_.push_back(s.UsedPose(f));
      pass.push_back(s.frames[f].pass);
      usable.push_back(s.Usable(f));
    }
    size_t columns = 0;  // a frame's points at most: one per column of each camera
    for (const auto& cam : ctx.probe.cameras) columns += cam.width;
    frames_.emplace(
        X_used_, pass, usable, ctx.probe.laser_plane_P, ctx.robust->free_space, columns);
  }
  for (int t = 0; t < std::max(1, threads); ++t) workers_.emplace_back([this] { Work(); });
}

ImageStream::~ImageStream() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (auto& w : workers_) w.join();
}

void ImageStream::RethrowIfFailed() {
  if (error_) std::rethrow_exception(error_);
}

void ImageStream::Push(int image) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    RethrowIfFailed();
    queue_.push_back(image);
  }
  work_ready_.notify_one();
}

void ImageStream::Finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  const int n = static_cast<int>(ctx_.session->images.size());
  progress_.wait(lock, [&] { return error_ || next_to_deliver_ == n; });
  RethrowIfFailed();
}

void ImageStream::Work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    work_ready_.wait(lock, [&] { return stopping_ || error_ || !queue_.empty(); });
    if (stopping_ || error_) return;
    const int image = queue_.front();
    queue_.pop_front();
    lock.unlock();
    bool delivering = false;
    try {
      ImageResult r = ProcessImage(ctx_, image);
      lock.lock();
      ready_.emplace(image, std::move(r));
      // One thread at a time delivers, in image order, outside the lock.
      if (delivering_ == 0) {
        ++delivering_;
        delivering = true;
        for (auto it = ready_.find(next_to_deliver_); it != ready_.end() && !error_;
             it = ready_.find(next_to_deliver_)) {
          ImageResult next = std::move(it->second);
          ready_.erase(it);
          lock.unlock();
          Deliver(&next);
          lock.lock();
          ++next_to_deliver_;
        }
        --delivering_;
        delivering = false;
        progress_.notify_all();
      }
    } catch (...) {
      if (!lock.owns_lock()) lock.lock();
      if (!error_) error_ = std::current_exception();
      if (delivering) --delivering_;
      progress_.notify_all();
      work_ready_.notify_all();
      return;
    }
  }
}

namespace {

// In every image of one frame, lets the other cameras choose among a column's candidates
// (cloud/cross_selection.h), all against the frame's first choices.
void Reselect(const ImageContext& ctx, std::vector<ImageResult>* frame) {
  std::vector<cloud::CandidateSets> sets(ctx.probe.cameras.size());
  for (const auto& r : *frame)
    sets.at(ctx.session->images[r.image].camera) = cloud::CandidateSetsOf(r.profile, r.passed_over);
  for (auto& r : *frame) {
    const cloud::ImageStripe stripe{ctx.session->images[r.image].camera,
                                    &r.passed_over,
                                    &r.profile,
                                    &r.points,
                                    &r.errors,
                                    &r.rejected};
    r.reselected =
        cloud::ReselectByOtherCameras(ctx.probe, sets, ctx.robust->two_camera, stripe).size();
  }
}

// Moves the points of the columns `reject` marks to the rejected ones with `reason`, and clears
// those columns of the profile.
void RejectColumns(const std::vector<bool>& reject,
                   image_proc::RejectReason reason,
                   ImageResult* r) {
  auto rejected = [&](size_t u) { return u < reject.size() && reject[u]; };
  cloud::PointCloud kept;
  std::vector<double> errors;
  for (size_t k = 0; k < r->points.size(); ++k) {
    const bool keep = !rejected(r->points[k].column);
    if (keep) kept.push_back(r->points[k]);
    if (!keep) r->rejected.Add(r->points[k], reason);
    if (!r->errors.empty()) (keep ? errors : r->rejected.errors).push_back(r->errors[k]);
  }
  r->points = std::move(kept);
  r->errors = std::move(errors);
  for (size_t u = 0; u < r->profile.size(); ++u)
    if (rejected(u)) r->profile[u].valid = false;
}

// The frame's profiles, one per camera.
std::vector<image_proc::StripeProfile> Profiles(const ImageContext& ctx,
                                                const std::vector<ImageResult>& frame) {
  std::vector<image_proc::StripeProfile> profiles(ctx.probe.cameras.size());
  for (const auto& r : frame) profiles.at(ctx.session->images[r.image].camera) = r.profile;
  return profiles;
}

// Per camera, the light each image's checks rejected, by column (not the checks across cameras
// and frames); a contrast rejection, too faint to trust, only agrees. It is read from the
// rejected points, so a frame without a pose (no points) has none: its points are dropped anyway.
std::vector<cloud::RejectedLight> RejectedLightOf(const ImageContext& ctx,
                                                  const std::vector<ImageResult>& frame) {
  using image_proc::RejectReason;
  std::vector<cloud::RejectedLight> light(ctx.probe.cameras.size());
  for (const auto& r : frame) {
    auto& cam = light.at(ctx.session->images[r.image].camera);
    cam.resize(r.profile.size());
    for (size_t k = 0; k < r.rejected.points.size(); ++k) {
      const auto reason = static_cast<RejectReason>(r.rejected.reasons[k]);
      const cloud::CloudPoint& q = r.rejected.points[k];
      if (reason == RejectReason::kTwoCamera || reason == RejectReason::kLaserShadow ||
          reason == RejectReason::kFreeSpace || q.column >= cam.size())
        continue;
      cam[q.column].push_back({q.row, q.intensity, reason != RejectReason::kContrast});
    }
  }
  return light;
}

// Cross-camera selection (with two_camera.reselect); then rejects, with RejectReason::kTwoCamera,
// every column that another camera contradicts (cloud::CrossCheck, against the choices made and,
// where it made none, the light it rejected),
// and with kLaserShadow every one behind a surface both cameras confirm (cloud/laser_shadow.h).
void CheckCameras(const ImageContext& ctx, std::vector<ImageResult>* frame) {
  const cloud::TwoCameraParams& params = ctx.robust->two_camera;
  if (params.reselect) Reselect(ctx, frame);
  const auto chosen = Profiles(ctx, *frame);
  const auto light = RejectedLightOf(ctx, *frame);
  std::vector<std::vector<cloud::CrossVerdict>> verdicts(chosen.size());
  for (size_t c = 0; c < chosen.size(); ++c)
    verdicts[c] = cloud::CrossCheck(ctx.probe, chosen, light, static_cast<int>(c), params);
  for (auto& r : *frame) {
    const auto& verdict = verdicts.at(ctx.session->images[r.image].camera);
    std::vector<bool> contradicted(verdict.size());
    for (size_t u = 0; u < verdict.size(); ++u)
      contradicted[u] = verdict[u] == cloud::CrossVerdict::kContradicted;
    RejectColumns(contradicted, image_proc::RejectReason::kTwoCamera, &r);
  }
  const auto shadowed = cloud::LaserShadowed(ctx.probe, Profiles(ctx, *frame), verdicts, params);
  for (auto& r : *frame) {
    RejectColumns(shadowed.at(ctx.session->images[r.image].camera),
                  image_proc::RejectReason::kLaserShadow,
                  &r);
    if (ctx.truth) r.comparison = Compare(r);
  }
}

// Counts one image's kept and rejected points, judged by the truth when it has one.
void AddRejections(const ImageResult& r, bool truth, cloud::RejectionStats* stats) {
  const double threshold = cloud::ErrorStats{}.outlier_threshold_mm;
  stats->reselected += r.reselected;
  for (double e : r.errors) stats->AddKept(e, threshold);
  const auto& rej = r.rejected;
  for (size_t k = 0; k < rej.points.size(); ++k)
    stats->AddRejected(static_cast<image_proc::RejectReason>(rej.reasons[k]),
                       truth ? rej.errors[k] : 0.0,
                       truth,
                       threshold);
}

}  // namespace

void ImageStream::Deliver(ImageResult* r) {
  const ScanSession& s = *ctx_.session;
  const int i = r->image;
  frame_.push_back(std::move(*r));
  const bool frame_done =
      i + 1 == static_cast<int>(s.images.size()) || s.images[i + 1].frame != s.images[i].frame;
  if (!frame_done) return;
  if (ctx_.robust && ctx_.robust->two_camera.enabled && frame_.size() > 1)
    CheckCameras(ctx_, &frame_);
  if (free_space_) {
    HoldForFreeSpace(i + 1 == static_cast<int>(s.images.size()));
    return;
  }
  for (auto& image : frame_) DeliverImage(&image);
  frame_.clear();
}

// Holds the checked frame in frame_, then delivers, in order, every held frame whose judges are
// all checked (all of them after the scan's last frame), and forgets the points of frames too
// old to judge any frame still held or to come.
void ImageStream::HoldForFreeSpace(bool last) {
  const uint32_t k = static_cast<uint32_t>(ctx_.session->images[frame_.front().image].frame);
  POVSCAN_THROW_UNLESS(static_cast<int>(k) > last_held_,
                       ctx_.dir.string(),
                       "the images of frame ",
                       k,
                       " do not follow each other in session.json");
  last_held_ = static_cast<int>(k);
  cloud::PointCloud& points = recent_[k];
  for (const auto& r : frame_) points.insert(points.end(), r.points.begin(), r.points.end());
  cloud::StreamJudges judges = frames_->JudgesOf(points, k);
  held_.push_back({std::move(frame_), std::move(judges)});
  frame_.clear();
  while (!held_.empty() && (last || held_.front().judges.last <= k)) {
    JudgeInFreeSpace(&held_.front());
    for (auto& image : held_.front().images) DeliverImage(&image);
    held_.pop_front();
  }
  const size_t n = ctx_.session->frames.size();
  uint32_t keep = k + 1 < n ? frames_->Earliest(k + 1) : k + 1;
  for (const auto& h : held_) {
    if (!h.judges.frames.empty()) keep = std::min(keep, h.judges.frames.front());
    keep =
        std::min(keep, static_cast<uint32_t>(ctx_.session->images[h.images.front().image].frame));
  }
  recent_.erase(recent_.begin(), recent_.lower_bound(keep));
}

// Rejects, with RejectReason::kFreeSpace, the points of the held frame that its judges find in
// their free space (cloud::FreeSpaceVotes over the frame's and its judges' checked points).
void ImageStream::JudgeInFreeSpace(HeldFrame* held) {
  std::vector<ImageResult>* frame = &held->images;
  const uint32_t k = static_cast<uint32_t>(ctx_.session->images[frame->front().image].frame);
  if (held->judges.frames.empty()) return;
  // The frame's points first, then its judges', frames renumbered from 0 (k is 0).
  cloud::PointCloud window = recent_.at(k);
  std::vector<RigidTransform> X{X_used_[k]};
  const size_t count = window.size();
  for (auto& q : window) q.frame = 0;
  for (uint32_t j : held->judges.frames) {
    const auto it = recent_.find(j);  // a frame without images never comes
    if (it == recent_.end()) continue;
    for (cloud::CloudPoint q : it->second) {
      q.frame = static_cast<uint32_t>(X.size());
      window.push_back(q);
    }
    X.push_back(X_used_[j]);
  }
  const cloud::FreeSpaceParams& params = ctx_.robust->free_space;
  const std::vector<int> votes =
      cloud::FreeSpaceVotes(window, X, ctx_.probe.laser_plane_P, params, 0, count);
  size_t next = 0;  // the frame's images' points, in the order HoldForFreeSpace joined them
  for (auto& r : *frame) {
    std::vector<bool> reject(r.profile.size(), false);
    for (const auto& q : r.points) reject.at(q.column) = votes[next++] >= params.min_votes;
    RejectColumns(reject, image_proc::RejectReason::kFreeSpace, &r);
    if (ctx_.truth) r.comparison = Compare(r);
  }
}

void ImageStream::DeliverImage(ImageResult* r) {
  const ScanSession& s = *ctx_.session;
  const SessionImage& info = s.images[r->image];
  const SessionFrame& frame = s.frames[info.frame];
  if (info.camera == 0 && frame.pass != last_pass_) {
    last_pass_ = frame.pass;
    events_->Emit([&](ScanObserver& o) { o.OnPassStarted({frame.pass, frame.index}); });
  }
  events_->Emit([&](ScanObserver& o) {
    o.OnProfileExtracted({r->image, info, r->pixels, r->profile, r->truth, r->ghosts});
  });
  ScanTotals& t = *totals_;
  ++t.images_done;
  t.points += r->points.size();
  t.points_per_camera.resize(std::max<size_t>(t.points_per_camera.size(), info.camera + 1), 0);
  t.points_per_camera[info.camera] += r->points.size();
  if (info.camera == 0 && !s.Usable(info.frame)) ++t.frames_flagged;
  if (ctx_.truth) {
    t.stripe.Add(r->comparison);
    t.errors.insert(t.errors.end(), r->errors.begin(), r->errors.end());
    const auto edges =
        cloud::AtDepthEdges(r->points, ctx_.config->probe, ctx_.true_poses, *ctx_.truth);
    t.at_edge.insert(t.at_edge.end(), edges.begin(), edges.end());
    if (t.coverage) t.coverage->Add(r->points);
  }
  t.robust = ctx_.robust != nullptr;
  if (ctx_.robust) AddRejections(*r, ctx_.truth != nullptr, &t.rejection);
  events_->Emit([&](ScanObserver& o) {
    o.OnPointsAdded({r->image,
                     info.frame,
                     info.camera,
                     r->points,
                     r->errors,
                     t,
                     ctx_.robust ? &r->rejected : nullptr});
  });
}

}  // namespace povscan::pipeline
