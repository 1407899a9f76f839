#include "pipeline/sheet_of_light_job.h"

#include <Eigen/Geometry>

#include "core/error.h"
#include "pipeline/scan_job.h"

namespace povscan::pipeline {

namespace fs = std::filesystem;
using Eigen::Vector3d;

const EnumNames<SheetOfLightStart>& SheetOfLightStartNames() {
  static const EnumNames<SheetOfLightStart> names = {
      {"design", SheetOfLightStart::kDesign}, {"chessboard", SheetOfLightStart::kChessboard}};
  return names;
}

SheetOfLightConfig LoadSheetOfLightConfig(const YamlNode& node) {
  YamlMap m(node);
  SheetOfLightConfig c;
  if (auto t = m.Maybe("target")) c.target = LoadSheetOfLightTarget(*t);
  m.Get("standoff_mm", &c.standoff_mm, Positive());
  m.Get("profile_step_mm", &c.profile_step_mm, Between(0.01, 20));
  m.Get("column_step", &c.column_step, Between(1, 64));
  m.GetEnum("start", &c.start, SheetOfLightStartNames());
  if (auto n = m.Maybe("perturbation")) {
    YamlMap p(*n);
    p.Get("rotation_deg", &c.perturbation.rotation_deg, Between(0, 10));
    p.Get("translation_mm", &c.perturbation.translation_mm, Between(0, 10));
    p.Get("plane_deg", &c.perturbation.plane_deg, Between(0, 10));
    p.Get("plane_mm", &c.perturbation.plane_mm, Between(0, 10));
    p.Get("focal_pct", &c.perturbation.focal_pct, Between(0, 10));
    p.Finish();
  }
  if (auto n = m.Maybe("estimation")) {
    YamlMap e(*n);
    e.GetEnum("intrinsics", &c.estimation.intrinsics, calib::SheetOfLightIntrinsicsNames());
    e.Get("outlier_mm", &c.estimation.outlier_mm, Positive());
    e.Get("start_outlier_mm", &c.estimation.start_outlier_mm, Positive());
    e.Get("edge_mm", &c.estimation.edge_mm, NonNegative());
    e.Get("rounds", &c.estimation.rounds, Between(1, 100));
    e.Get("max_evaluations", &c.estimation.max_evaluations, Between(10, 1e7));
    e.Finish();
  }
  m.Finish();
  return c;
}

SceneConfig SheetOfLightScene(const SceneConfig& scene, const SheetOfLightConfig& c) {
  SceneConfig s = scene;
  s.table.reset();
  s.workpiece.parts.clear();
  s.workpiece.albedo = c.target.albedo;
  Eigen::AlignedBox3d box;
  for (const MeshSolid& m : c.target.Solids_W()) {
    for (const auto& v : m.vertices) box.extend(v);
    s.workpiece.parts.push_back(m);
  }
  s.scan = robot::ScanParams{};
  s.scan.budget = scene.scan.budget;
  s.scan.pattern = robot::ScanPattern::kRaster;
  s.scan.pass_direction = robot::PassAxis::kY;
  // One pass: the region is the target's footprint along y, a line's width wide along x.
  const double cx = 0.5 * (box.min().x() + box.max().x());
  s.scan.region_min = {cx - 0.5, box.min().y()};
  s.scan.region_max = {cx + 0.5, box.max().y()};
  s.scan.standoff_mm = c.standoff_mm;
  // profile_step_mm apart at 100 frames per second.
  s.scan.frame_rate_hz = 100;
  s.scan.speed_mm_s = c.profile_step_mm * s.scan.frame_rate_hz;
  s.scan.transit_speed_mm_s = 0;
  // The foreshortening check refuses a face that one camera sees at grazing because the other
  // camera sees it better; but each camera is calibrated from its own samples, and the pyramid's
  // 56-degree faces are what fix its pose.
  s.robust.quality.max_foreshortening = 0;
  return s;
}

namespace {

// Collects each image's stripe samples and its frame's probe pose from the scan's events.
class ProfileCollector : public ScanObserver {
 public:
  ProfileCollector(const Probe& probe, int column_step)
      : X_PF_(probe.X_FP.inverse()), step_(column_step) {}

  void OnFramePlanned(const FramePlannedEvent& e) override {
    if (static_cast<int>(X_WF_.size()) <= e.frame.index) X_WF_.resize(e.frame.index + 1);
    // The robot reports the flange: the probe's pose through the true tool (as the real
    // controller reports the flange it drives).
    X_WF_[e.frame.index] = e.frame.X_TP() * X_PF_;
  }

  void OnProfileExtracted(const ProfileExtractedEvent& e) override {
    calib::SheetOfLightProfile p;
    p.camera = e.info.camera;
    p.X_WF = X_WF_.at(e.info.frame);
    for (size_t u = 0; u < e.profile.size(); u += step_)
      if (e.profile[u].valid) p.uv.emplace_back(static_cast<double>(u), e.profile[u].v);
    samples_ += p.uv.size();
    profiles_.push_back(std::move(p));
  }

  std::vector<calib::SheetOfLightProfile> profiles_;
  size_t samples_{0};

 private:
  RigidTransform X_PF_;
  size_t step_;
  std::vector<RigidTransform> X_WF_;
};

}  // namespace

SheetOfLightScan ScanSheetOfLightTarget(const SceneConfig& scene,
                                        const SheetOfLightConfig& c,
                                        const fs::path& dir,
                                        std::optional<int> processes,
                                        bool progress) {
  const SceneConfig s = SheetOfLightScene(scene, c);
  ProfileCollector collector(s.probe, c.column_step);
  ScanOptions o;
  o.processes = processes;
  o.progress = progress;
  o.coverage = false;
  o.html_report = false;
  o.observers = {&collector};
  const ScanSummary sum = RunScan(s, dir, o);
  SheetOfLightScan out;
  out.profiles = std::move(collector.profiles_);
  out.samples = collector.samples_;
  out.frames = sum.render.frames;
  out.images = sum.render.images;
  return out;
}

calib::SheetOfLightState DesignStart(const Probe& probe, const StartPerturbation& p) {
  calib::SheetOfLightState s;
  for (size_t k = 0; k < probe.cameras.size(); ++k) {
    const double sign = k % 2 ? -1 : 1;
    CameraModel cam = probe.cameras[k];
    cam.fx *= 1 + p.focal_pct / 100;
    cam.fy *= 1 - p.focal_pct / 100;
    s.cameras.push_back(cam);
    RigidTransform X_FC = probe.X_FP * cam.X_PC;
    X_FC.linear() =
        X_FC.linear() *
        Eigen::AngleAxisd(DegToRad(p.rotation_deg), Vector3d(1, 2 * sign, 1).normalized()).matrix();
    X_FC.translation() += p.translation_mm * Vector3d(0.6, -0.64 * sign, 0.48);
    s.X_FC.push_back(X_FC);
  }
  // y_P = 0 in the designed camera 0, turned about (1, 0, 1) of P and moved along its normal.
  const RigidTransform X_C0P = probe.cameras[0].X_PC.inverse();
  const Eigen::AngleAxisd turn(DegToRad(p.plane_deg), Vector3d(1, 0, 1).normalized());
  const Vector3d n = X_C0P.linear() * (turn * Vector3d::UnitY());
  s.plane_C0 = calib::Plane(n, -n.dot(X_C0P.translation()) + p.plane_mm);
  return s;
}

}  // namespace povscan::pipeline
