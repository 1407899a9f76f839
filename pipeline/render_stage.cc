#include "pipeline/render_stage.h"

#include <algorithm>
#include <cstdio>

#include "core/error.h"
#include "core/ray_caster.h"
#include "robot/collision.h"
#include "scene_gen/frame_job.h"
#include "scene_gen/light_band.h"
#include "scene_gen/overview.h"
#include "scene_gen/pov_writer.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;
using Eigen::Vector3d;

std::string FrameName(int frame, int cam) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "f%06d_cam%d", frame, cam);
  return buf;
}

namespace {

// The arm's capsules at frame i, in the world.
std::vector<robot::Capsule> ArmInWorld(const SceneConfig& c, const robot::ArmPlan& arm, size_t i) {
  auto caps = robot::ArmCapsules(c.robot->arm, arm.samples[i].q);
  for (auto& cap : caps) {
    cap.a = c.robot->X_WB * cap.a;
    cap.b = c.robot->X_WB * cap.b;
  }
  return caps;
}

// The teaching overview: one picture per `every` frames from the fixed third camera, framing the
// part, the probe's path and the arm in every pose shown.
void AddOverviewJobs(const SceneConfig& c,
                     const PlannedScan& scan,
                     const fs::path& dir,
                     const std::string& dep_key,
                     std::vector<scene_gen::RenderJob>* jobs) {
  const size_t every = static_cast<size_t>(scan.session.used.overview_every);
  if (every == 0) return;
  fs::create_directories(dir / "overview");
  const auto& frames = scan.plan.frames;
  Eigen::AlignedBox3d box = c.workpiece.Bounds();
  for (const auto& f : frames) box.extend(f.X_WP.translation());
  if (scan.arm)
    for (size_t i = 0; i < frames.size(); i += every)
      for (const auto& cap : ArmInWorld(c, *scan.arm, i))
        for (const Vector3d& p : {cap.a, cap.b}) {
          box.extend(p + Vector3d::Constant(cap.radius));
          box.extend(p - Vector3d::Constant(cap.radius));
        }
  const CameraModel cam = scene_gen::OverviewCamera(c.overview, box);
  const double floor_z =
      std::min(c.workpiece.Bounds().min().z(), c.robot ? c.robot->X_WB.translation().z() : 1e300) -
      0.5;
  const auto housing = robot::ProbeHousing(c.probe);
  int n = 0;
  for (size_t i = 0; i < frames.size(); i += every, ++n) {
    if (!scan.session.HoldsFrame(static_cast<int>(i))) continue;  // another shard's picture
    scene_gen::OverviewState st;
    st.X_WP = frames[i].X_WP;
    st.table_deg = frames[i].table_deg;
    st.housing_P = housing;
    if (scan.arm) st.arm_W = ArmInWorld(c, *scan.arm, i);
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
}

}  // namespace

std::vector<scene_gen::RenderJob> RenderJobs(const SceneConfig& c,
                                             const PlannedScan& scan,
                                             const fs::path& dir) {
  fs::create_directories(dir / "scenes");
  fs::create_directories(dir / "images");
  std::string dep_key =
      scene_gen::WriteWorkpieceInclude(c.workpiece, dir / "scenes" / "workpiece.inc");
  // Cameras with lens distortion render through a mesh camera (scene_gen/pov_writer.h) whose
  // include covers every row the session renders for that camera.
  std::vector<std::array<int, 2>> lens_rows(c.probe.cameras.size(), {0, -1});
  for (const SessionImage& im : scan.session.images) {
    auto& r = lens_rows.at(im.camera);
    r = r[1] < r[0] ? std::array<int, 2>{im.first_row, im.last_row}
                    : std::array<int, 2>{std::min(r[0], im.first_row), std::max(r[1], im.last_row)};
  }
  for (size_t k = 0; k < lens_rows.size(); ++k)
    if (lens_rows[k][1] < lens_rows[k][0]) lens_rows[k] = {0, c.probe.cameras[k].height - 1};
  const std::string lens_key = scene_gen::WriteLensIncludes(
      c.probe, lens_rows, c.render.supersample, c.render.antialias, dir / "scenes");
  if (!lens_key.empty()) dep_key = scene_gen::HashText(dep_key + lens_key);
  std::vector<scene_gen::RenderJob> jobs;
  jobs.reserve(scan.session.images.size());
  // Each image is rendered over the rows its light can reach (scene_gen/light_band.h) within the
  // session's rows; POV-Ray's antialiasing looks across pixels, so it keeps them all, as does
  // --full-frame, and a mirror shows the stripe off the lit surface. The session's rows stay the
  // extraction window.
  std::optional<RayCaster> band_truth;
  if (c.render.row_band && c.render.antialias == "none" && !scan.session.used.full_frame &&
      !c.workpiece.Reflects())
    band_truth.emplace(c.workpiece);
  for (const SessionImage& im : scan.session.images) {
    const RigidTransform& X_TP = scan.plan.frames.at(im.frame).X_TP;
    std::array<int, 2> rows = {im.first_row, im.last_row};
    if (band_truth) {
      const auto band =
          scene_gen::LitRowBand(c.probe, im.camera, X_TP, *band_truth, c.workpiece.PeakResponse());
      const int lo = rows[0], hi = rows[1];  // no light at all: one (black) row is rendered
      rows[0] = band ? std::clamp((*band)[0], lo, hi) : lo;
      rows[1] = band ? std::clamp((*band)[1], rows[0], hi) : lo;
    }
    jobs.push_back(scene_gen::FrameJob(
        c.probe, im.camera, X_TP, c.workpiece, dir / im.scene, dir / im.file, rows, dep_key));
  }
  AddOverviewJobs(c, scan, dir, dep_key, &jobs);
  return jobs;
}

scene_gen::RenderParams RenderSettings(const SceneConfig& c,
                                       std::optional<int> processes,
                                       std::optional<int> threads) {
  scene_gen::RenderParams rp = c.render;
  if (processes) rp.processes = *processes;
  if (threads) rp.threads = *threads;
  return rp;
}

std::optional<scene_gen::ImageProvenance> RenderProvenance(
    const std::vector<scene_gen::RenderJob>& jobs, const scene_gen::RenderParams& params) {
  if (jobs.empty()) return std::nullopt;
  auto p = scene_gen::ParseProvenance(scene_gen::Provenance(jobs[0], params), "render");
  p.key.clear();
  p.rows.clear();
  return p;
}

scene_gen::RenderStats RenderImages(const std::vector<scene_gen::RenderJob>& jobs,
                                    const scene_gen::RenderParams& params,
                                    const ScanSession& session,
                                    ScanEvents* events,
                                    const std::function<void(int)>& on_image) {
  const size_t images = session.images.size();
  auto ready = [&](size_t job, bool reused) {
    if (job >= images) return;  // an overview picture
    const int i = static_cast<int>(job);
    events->Emit([&](ScanObserver& o) { o.OnImageRendered({i, session.images[job], reused}); });
    if (on_image) on_image(i);
  };
  return scene_gen::RenderAll(jobs, params, {}, ready);
}

}  // namespace povscan::pipeline
