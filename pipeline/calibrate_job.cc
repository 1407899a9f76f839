#include "pipeline/calibrate_job.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calib/target_detection.h"
#include "core/error.h"
#include "image_proc/image_file.h"
#include "image_proc/sensor_model.h"
#include "image_proc/stripe_extractor.h"
#include "pipeline/scan_job.h"
#include "robot/arm_plan.h"
#include "scene_gen/calibration_scene.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"

namespace povscan::pipeline {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

CalibrateConfig LoadCalibrateConfig(const fs::path& file) {
  CalibrateConfig c;
  c.file = fs::absolute(file);
  const YamlNode root = LoadYamlFile(c.file);
  YamlMap m(root);
  c.scene = LoadSceneConfig(m.Need("scene").AsPath());
  const YamlNode targets = m.Need("targets");
  POVSCAN_THROW_UNLESS(targets.IsSequence() && !targets.Elements().empty(),
                       targets.Source(),
                       "a list of at least one target is needed (the first is the main one)");
  for (const auto& t : targets.Elements()) c.targets.push_back(LoadCalibrationTarget(t));
  if (auto n = m.Maybe("views")) {
    YamlMap v(*n);
    v.Get("standoff_mm", &c.views.standoff_mm, Positive());
    if (auto d = v.Maybe("depths_mm")) {
      c.views.depths_mm.clear();
      for (const auto& e : d->Elements()) c.views.depths_mm.push_back(e.AsDouble());
    }
    if (auto d = v.Maybe("tilts_deg")) {
      c.views.tilts_deg.clear();
      for (const auto& e : d->Elements()) {
        c.views.tilts_deg.push_back(e.AsDouble());
        CheckRange(e, e.AsDouble(), Between(0, 60));
      }
    }
    v.Get("azimuths", &c.views.azimuths, Between(1, 36));
    v.Get("roll_deg", &c.views.roll_deg, Between(0, 90));
    v.Finish();
  }
  if (auto n = m.Maybe("laser_plane")) {
    YamlMap v(*n);
    v.Get("inlier_mm", &c.plane.inlier_mm, Positive());
    v.Get("iterations", &c.plane.iterations, Between(1, 1e6));
    v.Finish();
  }
  m.Get("flood_irradiance", &c.flood_irradiance, Positive());
  if (auto n = m.Maybe("render")) c.scene.render = scene_gen::LoadRenderParams(*n);
  if (auto n = m.Maybe("sensor")) c.scene.sensor = image_proc::LoadSensorParams(*n);
  m.Finish();
  POVSCAN_THROW_UNLESS(!c.views.depths_mm.empty() && !c.views.tilts_deg.empty(),
                       c.file.string() + " key 'views'",
                       "needs at least one depth and one tilt");
  for (double d : c.views.depths_mm)
    POVSCAN_THROW_UNLESS(c.views.standoff_mm + d >= c.scene.probe.near_mm &&
                             c.views.standoff_mm + d <= c.scene.probe.far_mm,
                         c.file.string() + " key 'views.depths_mm'",
                         "standoff + depth ",
                         c.views.standoff_mm + d,
                         " mm is outside the probe's range ",
                         c.scene.probe.near_mm,
                         "-",
                         c.scene.probe.far_mm,
                         " mm");
  return c;
}

std::vector<RigidTransform> PlanCalibrationViews(const CalibrationViews& v,
                                                 const CalibrationTarget& t) {
  const Vector3d centre =
      t.X_WT * Vector3d(0.5 * (t.cols - 1) * t.pitch_mm, 0.5 * (t.rows - 1) * t.pitch_mm, 0);
  const Eigen::Matrix3d R_WT = t.X_WT.linear();
  const Vector3d n = R_WT.col(2), a1 = R_WT.col(0), a2 = R_WT.col(1);
  std::vector<RigidTransform> out;
  int k = 0;
  for (double depth : v.depths_mm)
    for (double tilt : v.tilts_deg) {
      const int azimuths = tilt == 0 ? 1 : v.azimuths;
      for (int j = 0; j < azimuths; ++j, ++k) {
        const double phi = 2 * M_PI * j / azimuths + M_PI / 4 * (k % 2);
        const double th = DegToRad(tilt);
        const Vector3d up =
            std::cos(th) * n + std::sin(th) * (std::cos(phi) * a1 + std::sin(phi) * a2);
        const double roll = DegToRad(k % 2 ? v.roll_deg : -v.roll_deg);
        const Vector3d x0 = std::cos(roll) * a1 + std::sin(roll) * n.cross(a1);
        const Vector3d z = -up;
        const Vector3d x = (x0 - x0.dot(z) * z).normalized();
        RigidTransform X = RigidTransform::Identity();
        X.linear().col(0) = x;
        X.linear().col(1) = z.cross(x);
        X.linear().col(2) = z;
        X.translation() = centre + (v.standoff_mm + depth) * up;
        out.push_back(X);
      }
    }
  return out;
}

namespace {

// The scene a calibration is checked for collisions in: the target plates, nothing else.
SceneConfig TargetScene(const CalibrateConfig& c) {
  SceneConfig s = c.scene;
  s.table.reset();
  s.workpiece.parts.clear();
  for (const auto& t : c.targets) {
    const auto box = t.PlateBox_T();
    const Vector3d size = box[1] - box[0];
    s.workpiece.parts.push_back(
        MakeBoxMesh(t.X_WT * box[0], t.X_WT.linear() * Eigen::Matrix3d(size.asDiagonal())));
  }
  return s;
}

// All views as one plan: a rest-to-rest transit to each view, one frame at its end.
robot::ScanPlan ViewPlan(const std::vector<RigidTransform>& poses) {
  robot::ScanPlan plan;
  double t = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    const RigidTransform& from = i ? poses[i - 1] : poses[0];
    robot::Move m;
    m.waypoints = {from, poses[i]};
    const double dist = (poses[i].translation() - from.translation()).norm();
    const double turn =
        Eigen::AngleAxisd(from.linear().transpose() * poses[i].linear()).angle() * 180 / M_PI;
    m.s = {0, std::max({dist, turn, 1e-3})};
    m.capture = {0};
    m.pass = {static_cast<int>(i)};
    m.profile.length = m.s[1];
    m.profile.v = 100;
    m.t0 = t;
    m.t1 = t + m.profile.Duration();
    t = m.t1;
    plan.moves.push_back(m);
    robot::ScanFrame f;
    f.index = static_cast<int>(i);
    f.time_s = t;
    f.pass = static_cast<int>(i);
    f.X_WP = f.X_TP = poses[i];
    plan.frames.push_back(f);
  }
  plan.passes = static_cast<int>(poses.size());
  plan.scan_time_s = t;
  return plan;
}

// A view the arm cannot hold (out of reach, a joint limit, near a singularity) is swung about the
// target's normal through its centre, which keeps the target centred and the tilt, until it can;
// the first refusal is rethrown if no swing helps.
RigidTransform ReachableView(const CalibrateConfig& c,
                             const CalibrationTarget& t,
                             const RigidTransform& X_WP) {
  if (!c.scene.robot) return X_WP;
  const Vector3d centre =
      t.X_WT * Vector3d(0.5 * (t.cols - 1) * t.pitch_mm, 0.5 * (t.rows - 1) * t.pitch_mm, 0);
  std::optional<Error> first;
  for (double swing : {0.0, 15.0, -15.0, 30.0, -30.0, 45.0, -45.0, 90.0, -90.0, 180.0}) {
    RigidTransform S = RigidTransform::Identity();
    S.linear() = Eigen::AngleAxisd(DegToRad(swing), t.X_WT.linear().col(2)).matrix();
    S.translation() = centre - S.linear() * centre;
    const RigidTransform X = S * X_WP;
    try {
      robot::PlanArm(*c.scene.robot, c.scene.probe.X_FP, ViewPlan({X}));
      return X;
    } catch (const Error& e) {
      if (!first) first = e;
    }
  }
  throw Error(c.file.string() + " key 'views'",
              Str("a calibration view the robot cannot take (swinging it about the target's normal "
                  "did not help): ",
                  first->what()));
}

bool Noisy(const image_proc::SensorParams& s) { return !image_proc::IsIdeal(s); }

std::string ImageName(size_t target, size_t view, int cam, scene_gen::CalibrationLight light) {
  char buf[64];
  std::snprintf(buf,
                sizeof(buf),
                "t%zu_v%02zu_cam%d_%s",
                target,
                view,
                cam,
                light == scene_gen::CalibrationLight::kFlood ? "flood" : "laser");
  return buf;
}

struct Station {
  size_t target{0}, view{0};
  RigidTransform X_WP;
};

// What the sensor delivers for one rendered image (CV_32F, 1 = full scale).
cv::Mat Digital(const CalibrateConfig& c,
                const fs::path& dir,
                const std::string& name,
                uint64_t seed) {
  const fs::path png = dir / "images" / (name + ".png");
  const cv::Mat raw = fs::exists(png) ? image_proc::ReadImageFile(png) : cv::Mat();
  POVSCAN_THROW_UNLESS(!raw.empty(), png.string(), "missing or unreadable image");
  cv::Mat f = image_proc::ToFloatImage(raw);
  if (!Noisy(c.scene.sensor)) return f;
  const cv::Mat dn = image_proc::ApplySensor(f, c.scene.sensor, seed);
  image_proc::WriteDigitalImage(dn, c.scene.sensor.bit_depth, dir / "sensor" / (name + ".tif"));
  return image_proc::NormalizeDigital(dn, c.scene.sensor.bit_depth);
}

void Add(std::vector<Scored>* s,
         const std::string& name,
         double est,
         double truth,
         const std::string& unit,
         std::optional<double> error = std::nullopt) {
  Scored x;
  x.name = name;
  x.estimate = est;
  x.truth = truth;
  x.unit = unit;
  x.error = error ? *error : std::abs(est - truth);
  x.error_pct = truth != 0 ? 100 * std::abs((est - truth) / truth) : 0;
  s->push_back(x);
}

void AddPose(std::vector<Scored>* s,
             const std::string& name,
             const RigidTransform& est,
             const RigidTransform& truth) {
  Add(s, name + ".rotation", 0, 0, "deg", calib::AngleBetweenDeg(est.linear(), truth.linear()));
  Add(s,
      name + ".translation",
      est.translation().norm(),
      truth.translation().norm(),
      "mm",
      (est.translation() - truth.translation()).norm());
}

}  // namespace

const Scored& CalibrateSummary::Score(const std::string& name) const {
  for (const auto& s : scores)
    if (s.name == name) return s;
  throw std::out_of_range(name);
}

namespace {

// Renders every station's images (flood for all targets, laser for the first): returns how many.
int RenderStations(const CalibrateConfig& c,
                   const std::vector<Station>& stations,
                   const fs::path& dir,
                   const CalibrateOptions& opt) {
  const Probe& probe = c.scene.probe;
  std::vector<std::array<int, 2>> full;
  for (const auto& cam : probe.cameras) full.push_back({0, cam.height - 1});
  const std::string lens_key = scene_gen::WriteLensIncludes(
      probe, full, c.scene.render.supersample, c.scene.render.antialias, dir / "scenes");
  const std::string dep_key = scene_gen::HashText(scene_gen::TemplatesKey() + lens_key);
  std::vector<scene_gen::RenderJob> jobs;
  for (const Station& s : stations)
    for (int k = 0; k < static_cast<int>(probe.cameras.size()); ++k)
      for (auto light :
           {scene_gen::CalibrationLight::kFlood, scene_gen::CalibrationLight::kLaser}) {
        if (light == scene_gen::CalibrationLight::kLaser && s.target != 0) continue;
        const std::string name = ImageName(s.target, s.view, k, light);
        scene_gen::RenderJob j;
        j.scene_file = dir / "scenes" / (name + ".pov");
        j.scene_text = scene_gen::CalibrationScene(
            probe, k, s.X_WP, c.targets[s.target], light, c.flood_irradiance);
        j.image_file = dir / "images" / (name + ".png");
        j.width = probe.cameras[k].width;
        j.height = probe.cameras[k].height;
        j.dependency_key = dep_key;
        j.mesh_camera = probe.cameras[k].distortion.Any();
        jobs.push_back(std::move(j));
      }
  scene_gen::RenderParams rp = c.scene.render;
  if (opt.processes) rp.processes = *opt.processes;
  const auto stats = scene_gen::RenderAll(jobs, rp);
  if (opt.progress)
    std::cerr << "calibrate: " << jobs.size() << " images (" << stats.rendered << " rendered, "
              << stats.reused << " reused) in " << std::setprecision(3) << stats.wall_s << " s\n";
  return static_cast<int>(jobs.size());
}

// Detections of one target by one camera: per station index (into `stations`), or none.
using Detections = std::vector<std::optional<calib::TargetView>>;

Detections Detect(const CalibrateConfig& c,
                  const std::vector<Station>& stations,
                  size_t target,
                  int cam,
                  const fs::path& dir) {
  Detections out(stations.size());
  const std::vector<Vector3d> f_T = c.targets[target].Features_T();
  for (size_t i = 0; i < stations.size(); ++i) {
    if (stations[i].target != target) continue;
    const std::string name =
        ImageName(target, stations[i].view, cam, scene_gen::CalibrationLight::kFlood);
    const cv::Mat img = Digital(c, dir, name, 1000003 * (i + 1) + cam);
    const auto uv = calib::DetectTarget(img, c.targets[target]);
    if (uv) out[i] = calib::TargetView{f_T, *uv};
  }
  return out;
}

std::vector<calib::TargetView> Found(const Detections& d) {
  std::vector<calib::TargetView> v;
  for (const auto& x : d)
    if (x) v.push_back(*x);
  return v;
}

// The laser points camera 0 saw at every first-target station, in its frame. (Camera 1's points
// mapped through the stereo pose would add its error, 0.06 deg measured, to the plane.)
std::vector<Vector3d> LaserPoints(const CalibrateConfig& c,
                                  const std::vector<Station>& stations,
                                  const std::vector<Detections>& det,
                                  const std::vector<CameraModel>& cams,
                                  const RigidTransform& X_C0C1,
                                  const fs::path& dir) {
  image_proc::ExtractorParams ep = c.scene.extractor;
  if (Noisy(c.scene.sensor) && !ep.background) ep.background = -1;
  std::vector<Vector3d> pts;
  for (size_t i = 0; i < stations.size(); ++i)
    for (int k = 0; k < 1; ++k) {
      if (stations[i].target != 0 || !det[k][i]) continue;
      const RigidTransform X_CT = calib::TargetPose(cams[k], *det[k][i]);
      const std::string name =
          ImageName(0, stations[i].view, k, scene_gen::CalibrationLight::kLaser);
      const cv::Mat img = Digital(c, dir, name, 2000003 * (i + 1) + k);
      std::vector<Vector2d> samples;
      const auto profile = image_proc::ExtractStripe(img, ep);
      for (size_t u = 0; u < profile.size(); ++u)
        if (profile[u].valid) samples.emplace_back(static_cast<double>(u), profile[u].v);
      for (const Vector3d& p : calib::StripeOnTarget(cams[k], samples, X_CT))
        pts.push_back(k == 0 ? p : Vector3d(X_C0C1 * p));
    }
  return pts;
}

// The calibrated probe frame: the designed camera-0 pose corrected by the least rotation that
// takes the estimated plane to y = 0, about the design origin's foot on it (docs/calibration.md).
RigidTransform CalibratedCam0InProbe(const calib::Plane& plane_C0, const RigidTransform& X_PC0) {
  calib::Plane h = plane_C0;
  h.transform(X_PC0.linear(), Eigen::Isometry);
  h.offset() -= h.normal().dot(X_PC0.translation());
  if (h.normal().y() < 0) h = calib::Plane(-h.normal(), -h.offset());
  const Vector3d foot = -h.offset() * h.normal();
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(h.normal(), Vector3d::UnitY()).toRotationMatrix();
  RigidTransform f = RigidTransform::Identity();
  f.linear() = R;
  f.translation() = -R * foot;
  return f * X_PC0;
}

// The target a figure is checked against in the list (docs/calibration.md), if any.
std::string TargetOf(const Scored& s) {
  const auto ends = [&](const std::string& tail) {
    return s.name.size() >= tail.size() &&
           s.name.compare(s.name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (s.name.rfind("target", 0) == 0) return "";
  if (ends(".reprojection_rms") && s.name.rfind("stereo", 0) != 0) return "<= 0.05 px";
  if (ends(".fx") || ends(".fy")) return "<= 0.05 %";
  if (ends(".cx") || ends(".cy")) return "<= 0.3 px";
  if (ends(".k1") && s.truth != 0) return "<= 2 %";
  if (s.name == "laser_plane.normal") return "<= 0.01 deg";
  if (s.name == "laser_plane.offset_at_150mm") return "<= 5 um";
  return "";
}

void WriteReports(const CalibrateConfig& c, const CalibrateSummary& out, const fs::path& dir) {
  nlohmann::ordered_json j;
  j["config"] = c.file.string();
  j["probe_id"] = out.calibration.probe_id;
  j["views"] = out.views;
  j["images"] = out.images;
  j["hand_eye_best"] = out.hand_eye_best.empty() ? "" : out.hand_eye_best[0];
  nlohmann::ordered_json figures = nlohmann::ordered_json::array();
  std::ostringstream md;
  md << std::setprecision(6);
  md << "# Calibration against the truth\n\nConfig `" << c.file.filename().string() << "`, probe `"
     << out.calibration.probe_id << "`, " << out.views << " views of " << c.targets[0].Describe()
     << ", " << out.images << " images. Best hand-eye method: "
     << (out.hand_eye_best.empty() ? "-" : out.hand_eye_best[0])
     << ".\n\n| figure | estimate | truth | error | error % | unit | target |\n"
        "| --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& s : out.scores) {
    nlohmann::ordered_json f;
    f["name"] = s.name;
    f["estimate"] = s.estimate;
    f["truth"] = s.truth;
    f["error"] = s.error;
    f["error_pct"] = s.error_pct;
    f["unit"] = s.unit;
    f["target"] = TargetOf(s);
    figures.push_back(f);
    md << "| " << s.name << " | " << s.estimate << " | " << s.truth << " | " << s.error << " | "
       << (s.truth != 0 ? Str(s.error_pct) : "") << " | " << s.unit << " | " << TargetOf(s)
       << " |\n";
  }
  j["figures"] = figures;
  std::ofstream(dir / "calibration.json") << j.dump(2) << "\n";
  std::ofstream(dir / "calibration.md") << md.str();
}

}  // namespace

std::string CalibrateSummary::BriefReport() const {
  std::ostringstream os;
  os << std::setprecision(4);
  for (const auto& s : scores) {
    if (s.name.find(".X_") != std::string::npos || s.name.find("hand_eye") == 0 ||
        s.name.find("laser_plane") == 0 || s.name.find("reprojection") != std::string::npos ||
        s.name.find(".fx") != std::string::npos || s.name.find(".cx") != std::string::npos ||
        s.name.find(".k1") != std::string::npos || s.name.find("tool") == 0)
      os << "  " << s.name << ": error " << s.error << " " << s.unit << "\n";
  }
  return os.str();
}

CalibrateSummary RunCalibration(const CalibrateConfig& c,
                                const fs::path& dir,
                                const CalibrateOptions& opt) {
  const Probe& truth = c.scene.probe;
  const int n_cam = static_cast<int>(truth.cameras.size());
  const std::string src = c.file.string();
  // Stations, checked for reach and collisions before anything renders.
  std::vector<Station> stations;
  for (size_t t = 0; t < c.targets.size(); ++t) {
    const auto poses = PlanCalibrationViews(c.views, c.targets[t]);
    for (size_t v = 0; v < poses.size(); ++v)
      stations.push_back({t, v, ReachableView(c, c.targets[t], poses[v])});
  }
  std::vector<RigidTransform> poses;
  for (const auto& s : stations) poses.push_back(s.X_WP);
  const robot::ScanPlan plan = ViewPlan(poses);
  const SceneConfig targets_scene = TargetScene(c);
  std::optional<robot::ArmPlan> arm;
  if (c.scene.robot) arm = robot::PlanArm(*c.scene.robot, truth.X_FP, plan);
  CheckScanClearance(targets_scene, plan, arm ? &*arm : nullptr);
  fs::create_directories(dir / "images");
  if (Noisy(c.scene.sensor)) fs::create_directories(dir / "sensor");

  CalibrateSummary out;
  out.images = RenderStations(c, stations, dir, opt);
  // Intrinsics per target and camera; the first target's go on.
  std::vector<std::vector<Detections>> det(c.targets.size());
  std::vector<CameraModel> cams(n_cam);
  std::vector<calib::IntrinsicsResult> intr(n_cam);
  for (size_t t = 0; t < c.targets.size(); ++t)
    for (int k = 0; k < n_cam; ++k) {
      det[t].push_back(Detect(c, stations, t, k, dir));
      const std::string where = Str(src,
                                    " key 'targets[",
                                    t,
                                    "]' (",
                                    c.targets[t].Describe(),
                                    ", camera ",
                                    truth.cameras[k].name,
                                    ")");
      const auto r = calib::CalibrateIntrinsics(
          Found(det[t][k]), truth.cameras[k].width, truth.cameras[k].height, where);
      const std::string p = Str(t == 0 ? "" : Str("target", t, "."), truth.cameras[k].name, ".");
      const CameraModel& tc = truth.cameras[k];
      Add(&out.scores, p + "fx", r.K(0, 0), tc.fx, "px");
      Add(&out.scores, p + "fy", r.K(1, 1), tc.fy, "px");
      Add(&out.scores, p + "cx", r.K(0, 2), tc.cx, "px");
      Add(&out.scores, p + "cy", r.K(1, 2), tc.cy, "px");
      const auto ek = r.distortion.Coefficients(), tk = tc.distortion.Coefficients();
      const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
      for (int i = 0; i < 5; ++i) Add(&out.scores, p + names[i], ek[i], tk[i], "");
      Add(&out.scores, p + "reprojection_rms", r.rms_px, 0, "px");
      Add(&out.scores, p + "views", static_cast<double>(r.X_CT.size()), 0, "");
      if (t == 0) {
        intr[k] = r;
        cams[k] = calib::ModelOf(r, tc);
      }
    }
  out.views = static_cast<int>(Found(det[0][0]).size());
  // Stereo: views of the first target both cameras found.
  std::vector<calib::TargetView> v0, v1;
  for (size_t i = 0; i < stations.size(); ++i)
    if (det[0][0][i] && det[0][1][i]) {
      v0.push_back(*det[0][0][i]);
      v1.push_back(*det[0][1][i]);
    }
  POVSCAN_THROW_UNLESS(v0.size() >= 3,
                       src,
                       "too few views where both cameras see the target: ",
                       v0.size(),
                       ", at least 3 needed");
  double stereo_rms = 0;
  const RigidTransform X_C0C1 = calib::StereoPose(cams[0], cams[1], v0, v1, &stereo_rms);
  const RigidTransform true_C0C1 = truth.cameras[0].X_PC.inverse() * truth.cameras[1].X_PC;
  AddPose(&out.scores, "stereo.X_C0C1", X_C0C1, true_C0C1);
  Add(&out.scores, "stereo.reprojection_rms", stereo_rms, 0, "px");
  // The laser plane in camera 0.
  const auto pts = LaserPoints(c, stations, det[0], cams, X_C0C1, dir);
  const calib::PlaneFit fit = calib::FitPlane(pts, c.plane, src + " key 'laser_plane'");
  const RigidTransform X_C0P = truth.cameras[0].X_PC.inverse();
  const calib::Plane true_plane(X_C0P.linear() * Vector3d::UnitY(), X_C0P.translation());
  const double normal_err =
      std::acos(std::min(1.0, std::abs(fit.plane.normal().dot(true_plane.normal())))) * 180 / M_PI;
  Add(&out.scores, "laser_plane.normal", 0, 0, "deg", normal_err);
  const Vector3d at150 = X_C0P * Vector3d(0, 0, 150);  // on the true plane, 150 mm from O
  Add(&out.scores,
      "laser_plane.offset_at_150mm",
      0,
      0,
      "um",
      1000 * std::abs(fit.plane.signedDistance(at150)));
  Add(&out.scores,
      "laser_plane.points",
      static_cast<double>(fit.inliers),
      static_cast<double>(pts.size()),
      "");
  Add(&out.scores, "laser_plane.fit_rms", 1000 * fit.rms_mm, 0, "um");
  // Hand-eye: camera 0 on the flange, from the first target's stations.
  std::vector<RigidTransform> X_BF, X_CT;
  const RigidTransform X_BW =
      c.scene.robot ? c.scene.robot->X_WB.inverse() : RigidTransform::Identity();
  for (size_t i = 0; i < stations.size(); ++i)
    if (det[0][0][i]) {
      X_BF.push_back(X_BW * stations[i].X_WP * truth.X_FP.inverse());
      X_CT.push_back(calib::TargetPose(cams[0], *det[0][0][i]));
    }
  const RigidTransform true_FC0 = truth.X_FP * truth.cameras[0].X_PC;
  double best_deg = 1e300;
  RigidTransform X_FC0 = RigidTransform::Identity();
  for (auto m : calib::kHandEyeMethods) {
    const auto solved = calib::SolveHandEye(X_BF, X_CT, m, src);
    Add(&out.scores,
        Str("hand_eye.", calib::HandEyeMethodName(m), ".solved"),
        solved ? 1 : 0,
        1,
        "");
    if (!solved) continue;
    const RigidTransform e = *solved;
    AddPose(&out.scores, Str("hand_eye.", calib::HandEyeMethodName(m)), e, true_FC0);
    const double deg = calib::AngleBetweenDeg(e.linear(), true_FC0.linear()) +
                       (e.translation() - true_FC0.translation()).norm();  // deg + mm
    if (deg < best_deg) {
      best_deg = deg;
      X_FC0 = e;
      out.hand_eye_best = {calib::HandEyeMethodName(m)};
    }
  }
  POVSCAN_THROW_UNLESS(!out.hand_eye_best.empty(),
                       src,
                       "no hand-eye method solved these views; vary the views' rotations");
  // The calibrated probe frame, the cameras in it and the tool.
  const RigidTransform X_PC0 = CalibratedCam0InProbe(fit.plane, truth.cameras[0].X_PC);
  const RigidTransform X_PC1 = X_PC0 * X_C0C1;
  AddPose(&out.scores, truth.cameras[0].name + ".X_PC", X_PC0, truth.cameras[0].X_PC);
  AddPose(&out.scores, truth.cameras[1].name + ".X_PC", X_PC1, truth.cameras[1].X_PC);
  const RigidTransform X_FP = X_FC0 * X_PC0.inverse();
  AddPose(&out.scores, "tool.X_FP", X_FP, truth.X_FP);
  calib::ProbeCalibration& cal = out.calibration;
  cal.probe_id = ProbeIdentity(truth);
  cal.X_FP = X_FP;
  for (int k = 0; k < n_cam; ++k) {
    calib::CameraCalibration cc;
    cc.name = truth.cameras[k].name;
    cc.width = truth.cameras[k].width;
    cc.height = truth.cameras[k].height;
    cc.K = intr[k].K;
    cc.distortion = intr[k].distortion;
    cc.X_PC = k == 0 ? X_PC0 : X_PC1;
    cc.reprojection_rms_px = intr[k].rms_px;
    cal.cameras.push_back(cc);
  }
  calib::WriteCalibration(cal, dir / "calibration.yaml");
  WriteReports(c, out, dir);
  return out;
}

Probe CalibratedProbe(const SceneConfig& config, const fs::path& file) {
  return calib::ProbeFromCalibration(config.probe, calib::ReadCalibration(file), file.string());
}

}  // namespace povscan::pipeline
