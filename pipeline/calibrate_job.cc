#include "pipeline/calibrate_job.h"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "calib/robot_bundle.h"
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

const EnumNames<CalibrationMethod>& CalibrationMethodNames() {
  static const EnumNames<CalibrationMethod> names = {
      {"chessboard", CalibrationMethod::kChessboard},
      {"sheet_of_light", CalibrationMethod::kSheetOfLight},
      {"both", CalibrationMethod::kBoth}};
  return names;
}

namespace {

// `sheet_of_light:`: required by the methods that use it, refused by the one that does not.
void LoadSheetOfLight(YamlMap& m, CalibrateConfig* c) {
  const auto node = m.Maybe("sheet_of_light");
  const std::string method = NameOf(CalibrationMethodNames(), c->method);
  if (c->method == CalibrationMethod::kChessboard) {
    POVSCAN_THROW_UNLESS(!node,
                         node ? node->Source() : "",
                         "is not used by method chessboard (use method: sheet_of_light or both)");
    return;
  }
  POVSCAN_THROW_UNLESS(
      node, c->file.string() + " key 'sheet_of_light'", "is required by method ", method);
  c->sheet_of_light = LoadSheetOfLightConfig(*node);
  POVSCAN_THROW_UNLESS(c->method == CalibrationMethod::kBoth ||
                           c->sheet_of_light->start != SheetOfLightStart::kChessboard,
                       c->file.string() + " key 'sheet_of_light.start'",
                       "'chessboard' needs method: both (the chessboard's estimate to start from)");
}

// The `views:` block into *views (each key optional).
void LoadViews(const YamlNode& node, CalibrationViews* views) {
  YamlMap v(node);
  v.Get("standoff_mm", &views->standoff_mm, Positive());
  if (auto d = v.Maybe("depths_mm")) {
    views->depths_mm.clear();
    for (const auto& e : d->Elements()) views->depths_mm.push_back(e.AsDouble());
  }
  if (auto d = v.Maybe("tilts_deg")) {
    views->tilts_deg.clear();
    for (const auto& e : d->Elements()) {
      views->tilts_deg.push_back(e.AsDouble());
      CheckRange(e, e.AsDouble(), Between(0, 60));
    }
  }
  v.Get("azimuths", &views->azimuths, Between(1, 36));
  v.Get("roll_deg", &views->roll_deg, Between(0, 90));
  v.Get("golden_rolls", &views->golden_rolls);
  v.Finish();
}

// The `laser_plane:` block into c->plane.
void LoadPlaneFit(const YamlNode& node, CalibrateConfig* c) {
  YamlMap v(node);
  v.Get("inlier_mm", &c->plane.inlier_mm, Positive());
  v.Get("iterations", &c->plane.iterations, Between(1, 1e6));
  v.Finish();
}

// The `bundle:` block into c->bundle.
void LoadBundle(const YamlNode& node, CalibrateConfig* c) {
  YamlMap v(node);
  v.Get("refine_intrinsics", &c->bundle.refine_intrinsics);
  v.Get("fix_k3", &c->bundle.fix_k3);
  v.Get("max_iterations", &c->bundle.max_iterations, Between(1, 10000));
  v.Finish();
}

}  // namespace

CalibrateConfig LoadCalibrateConfig(const fs::path& file) {
  CalibrateConfig c;
  c.file = fs::absolute(file);
  const YamlNode root = LoadYamlFile(c.file);
  YamlMap m(root);
  c.scene = LoadSceneConfig(m.Need("scene").AsPath());
  m.GetEnum("method", &c.method, CalibrationMethodNames());
  if (c.method != CalibrationMethod::kSheetOfLight) {
    const YamlNode targets = m.Need("targets");
    POVSCAN_THROW_UNLESS(targets.IsSequence() && !targets.Elements().empty(),
                         targets.Source(),
                         "a list of at least one target is needed (the first is the main one)");
    for (const auto& t : targets.Elements()) c.targets.push_back(LoadCalibrationTarget(t));
  }
  LoadSheetOfLight(m, &c);
  if (auto n = m.Maybe("views")) LoadViews(*n, &c.views);
  if (auto n = m.Maybe("laser_plane")) LoadPlaneFit(*n, &c);
  if (auto n = m.Maybe("bundle")) LoadBundle(*n, &c);
  m.Get("flood_irradiance", &c.flood_irradiance, Positive());
  m.GetEnum("corner_refinement", &c.corner_refinement, calib::CornerRefinementNames());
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
        // +-roll_deg alternately, or spread over [-roll_deg, roll_deg] by the golden ratio: varied
        // turns about the optical axis separate the principal point from the camera's rotation
        // on the flange.
        const double golden = k * 0.6180339887498949 - std::floor(k * 0.6180339887498949);
        const double roll = DegToRad(v.golden_rolls ? v.roll_deg * (2 * golden - 1)
                                                    : (k % 2 ? 1 : -1) * v.roll_deg);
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

// The images of `stations` per camera: flood light for every target, the laser on the first.
int StationImages(const std::vector<Station>& stations, int cameras) {
  int n = 0;
  for (const Station& s : stations) n += cameras * (s.target == 0 ? 2 : 1);
  return n;
}

// Job i of `jobs` when i mod N = K; throws Error naming --shard when that is none.
std::vector<scene_gen::RenderJob> ShardOf(const std::vector<scene_gen::RenderJob>& jobs,
                                          const scene_gen::ShardSpec& shard) {
  const int n = static_cast<int>(jobs.size());
  POVSCAN_THROW_UNLESS(shard.FramesOf(n) > 0,
                       "--shard",
                       "shard ",
                       shard.Name(),
                       " has no image: the calibration renders only ",
                       n,
                       ", so use at most ",
                       n,
                       " shards");
  std::vector<scene_gen::RenderJob> mine;
  for (int i = 0; i < n; ++i)
    if (shard.Owns(i)) mine.push_back(jobs[i]);
  return mine;
}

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
  if (opt.shard) jobs = ShardOf(jobs, *opt.shard);
  scene_gen::RenderParams rp = c.scene.render;
  if (opt.processes) rp.processes = *opt.processes;
  const auto stats = scene_gen::RenderAll(jobs, rp);
  if (opt.progress)
    std::cerr << "calibrate: " << (opt.shard ? Str("shard ", opt.shard->Name(), ": ") : "")
              << jobs.size() << " images (" << stats.rendered << " rendered, " << stats.reused
              << " reused) in " << std::setprecision(3) << stats.wall_s << " s\n";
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
    const auto uv = calib::DetectTarget(img, c.targets[target], c.corner_refinement);
    if (uv) out[i] = calib::TargetView{f_T, *uv};
  }
  return out;
}

// The RMS distance of camera `cam`'s detected features from the true projections of the features
// (the scene's exact camera and target poses): the corner localisation error, for the report.
double CornerErrorRms(const CalibrateConfig& c,
                      const std::vector<Station>& stations,
                      const Detections& det,
                      int cam) {
  const CameraModel& tc = c.scene.probe.cameras[cam];
  double ss = 0;
  size_t n = 0;
  for (size_t i = 0; i < stations.size(); ++i) {
    if (!det[i]) continue;
    const RigidTransform X_CT =
        (stations[i].X_WP * tc.X_PC).inverse() * c.targets[stations[i].target].X_WT;
    for (size_t f = 0; f < det[i]->p_T.size(); ++f, ++n)
      ss += (tc.ProjectCamera(X_CT * det[i]->p_T[f]) - det[i]->uv[f]).squaredNorm();
  }
  return n ? std::sqrt(ss / static_cast<double>(n)) : 0;
}

std::vector<calib::TargetView> Found(const Detections& d) {
  std::vector<calib::TargetView> v;
  for (const auto& x : d)
    if (x) v.push_back(*x);
  return v;
}

// The target a figure is checked against in the list (docs/calibration.md), if any.
std::string TargetOf(const Scored& s) {
  const auto ends = [&](const std::string& tail) {
    return s.name.size() >= tail.size() &&
           s.name.compare(s.name.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (s.name.rfind("target", 0) == 0 || s.name.find(".zhang.") != std::string::npos) return "";
  if (s.name == "hand_eye.refined.rotation") return "<= 0.02 deg";
  if (s.name == "hand_eye.refined.translation") return "<= 0.05 mm";
  if (ends(".reprojection_rms") && s.name.rfind("stereo", 0) != 0) return "<= 0.05 px";
  if (ends(".fx") || ends(".fy")) return "<= 0.05 %";
  if (ends(".cx") || ends(".cy")) return "<= 0.3 px";
  if (ends(".k1") && s.truth != 0) return "<= 2 %";
  if (s.name == "laser_plane.normal" || s.name == "laser_plane.flange.normal") return "<= 0.01 deg";
  if (s.name == "laser_plane.offset_at_150mm" || s.name == "laser_plane.flange.offset_at_150mm")
    return "<= 5 um";
  return "";
}

void WriteReports(const CalibrateConfig& c, const CalibrateSummary& out, const fs::path& dir) {
  nlohmann::ordered_json j;
  j["config"] = c.file.string();
  j["probe_id"] = ProbeIdentity(c.scene.probe);
  j["method"] = NameOf(CalibrationMethodNames(), c.method);
  if (out.sheet_of_light) j["sheet_of_light_rms_mm"] = out.sheet_of_light_rms_mm;
  j["views"] = out.views;
  j["images"] = out.images;
  j["hand_eye_best"] = out.hand_eye_best.empty() ? "" : out.hand_eye_best[0];
  nlohmann::ordered_json figures = nlohmann::ordered_json::array();
  std::ostringstream md;
  md << std::setprecision(6);
  md << "# Calibration against the truth\n\nConfig `" << c.file.filename().string() << "`, probe `"
     << ProbeIdentity(c.scene.probe) << "`, method " << NameOf(CalibrationMethodNames(), c.method)
     << ". ";
  if (!c.targets.empty())
    md << out.views << " views of " << c.targets[0].Describe() << ", " << out.images
       << " images. Best hand-eye method: "
       << (out.hand_eye_best.empty() ? "-" : out.hand_eye_best[0]) << ". ";
  if (out.sheet_of_light)
    md << "Sheet-of-light (one scan of the ramp and pyramid): RMS distance to the target "
       << 1000 * out.sheet_of_light_rms_mm << " um (HALCON's one figure).";
  md << "\n\n| figure | estimate | truth | error | error % | unit | target |\n"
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
        s.name.find(".k1") != std::string::npos || s.name.find("tool") == 0 ||
        s.name == "sheet_of_light.rms" || s.name.find("sheet_of_light.tool") == 0 ||
        s.name.find("sheet_of_light.hand_eye") == 0 ||
        s.name.find("sheet_of_light.laser_plane") == 0)
      os << "  " << s.name << ": error " << s.error << " " << s.unit << "\n";
  }
  return os.str();
}

namespace {

// Every station of every target, checked for reach and collisions before anything renders.
std::vector<Station> PlanStations(const CalibrateConfig& c) {
  std::vector<Station> stations;
  for (size_t t = 0; t < c.targets.size(); ++t) {
    const auto poses = PlanCalibrationViews(c.views, c.targets[t]);
    for (size_t v = 0; v < poses.size(); ++v)
      stations.push_back({t, v, ReachableView(c, c.targets[t], poses[v])});
  }
  std::vector<RigidTransform> poses;
  for (const auto& s : stations) poses.push_back(s.X_WP);
  const robot::ScanPlan plan = ViewPlan(poses);
  std::optional<robot::ArmPlan> arm;
  if (c.scene.robot) arm = robot::PlanArm(*c.scene.robot, c.scene.probe.X_FP, plan);
  CheckScanClearance(TargetScene(c), plan, arm ? &*arm : nullptr);
  return stations;
}

void AddIntrinsics(std::vector<Scored>* scores,
                   const std::string& prefix,
                   const CameraModel& est,
                   const CameraModel& truth,
                   std::optional<double> rms_px) {
  Add(scores, prefix + "fx", est.fx, truth.fx, "px");
  Add(scores, prefix + "fy", est.fy, truth.fy, "px");
  Add(scores, prefix + "cx", est.cx, truth.cx, "px");
  Add(scores, prefix + "cy", est.cy, truth.cy, "px");
  const auto ek = est.distortion.Coefficients(), tk = truth.distortion.Coefficients();
  const char* names[5] = {"k1", "k2", "p1", "p2", "k3"};
  for (int i = 0; i < 5; ++i) Add(scores, prefix + names[i], ek[i], tk[i], "");
  if (rms_px) Add(scores, prefix + "reprojection_rms", *rms_px, 0, "px");
}

// Zhang's intrinsics of every camera from every target; the first target's are returned (they
// start the robot-pose refinement), the others are only scored.
std::vector<calib::IntrinsicsResult> ZhangIntrinsics(const CalibrateConfig& c,
                                                     const std::vector<Station>& stations,
                                                     const fs::path& dir,
                                                     std::vector<std::vector<Detections>>* det,
                                                     std::vector<Scored>* scores) {
  const Probe& truth = c.scene.probe;
  const int n_cam = static_cast<int>(truth.cameras.size());
  std::vector<calib::IntrinsicsResult> intr(n_cam);
  det->assign(c.targets.size(), {});
  for (size_t t = 0; t < c.targets.size(); ++t)
    for (int k = 0; k < n_cam; ++k) {
      (*det)[t].push_back(Detect(c, stations, t, k, dir));
      const CameraModel& tc = truth.cameras[k];
      const std::string where = Str(c.file.string(),
                                    " key 'targets[",
                                    t,
                                    "]' (",
                                    c.targets[t].Describe(),
                                    ", camera ",
                                    tc.name,
                                    ")");
      const auto r = calib::CalibrateIntrinsics(Found((*det)[t][k]), tc.width, tc.height, where);
      const std::string p = Str(t == 0 ? "" : Str("target", t, "."), tc.name, ".zhang.");
      AddIntrinsics(scores, p, calib::ModelOf(r, tc), tc, r.rms_px);
      Add(scores, p + "views", static_cast<double>(r.X_CT.size()), 0, "");
      Add(scores, p + "corner_error_rms", CornerErrorRms(c, stations, (*det)[t][k], k), 0, "px");
      if (t == 0) intr[k] = r;
    }
  return intr;
}

// The five closed-form hand-eye solutions of camera 0 (scored); returns the one whose chain
// X_BF_i X_FC X_CT_i puts the fixed target at the most consistent place over the stations (the
// spread of its position, no truth involved), and writes that target pose.
RigidTransform ClosedFormHandEye(const std::vector<RigidTransform>& X_BF,
                                 const std::vector<RigidTransform>& X_CT,
                                 const RigidTransform& true_FC0,
                                 const std::string& src,
                                 CalibrateSummary* out,
                                 RigidTransform* X_BT) {
  double best_spread = 1e300;
  RigidTransform best = RigidTransform::Identity();
  for (auto m : calib::kHandEyeMethods) {
    const std::string name = calib::HandEyeMethodName(m);
    const auto solved = calib::SolveHandEye(X_BF, X_CT, m, src);
    Add(&out->scores, "hand_eye." + name + ".solved", solved ? 1 : 0, 1, "");
    if (!solved) continue;
    AddPose(&out->scores, "hand_eye." + name, *solved, true_FC0);
    std::vector<Vector3d> p;
    Vector3d mean = Vector3d::Zero();
    for (size_t i = 0; i < X_BF.size(); ++i) {
      p.push_back((X_BF[i] * *solved * X_CT[i]).translation());
      mean += p.back() / static_cast<double>(X_BF.size());
    }
    double spread = 0;
    for (const auto& q : p) spread += (q - mean).squaredNorm();
    Add(&out->scores, "hand_eye." + name + ".target_spread", std::sqrt(spread / p.size()), 0, "mm");
    if (spread < best_spread) {
      best_spread = spread;
      best = *solved;
      *X_BT = X_BF[0] * *solved * X_CT[0];
      out->hand_eye_best = {name};
    }
  }
  POVSCAN_THROW_UNLESS(!out->hand_eye_best.empty(),
                       src,
                       "no hand-eye method solved these views; vary the views' rotations");
  return best;
}

// The laser points camera 0 saw at every first-target station, in its frame, on the target plane
// the refined robot chain places at that station.
std::vector<Vector3d> LaserPointsOnChain(const CalibrateConfig& c,
                                         const std::vector<Station>& stations,
                                         const std::vector<RigidTransform>& X_BF,
                                         const calib::RobotBundleResult& chain,
                                         const fs::path& dir) {
  image_proc::ExtractorParams ep = c.scene.extractor;
  if (Noisy(c.scene.sensor) && !ep.background) ep.background = -1;
  std::vector<Vector3d> pts;
  for (size_t i = 0; i < stations.size(); ++i) {
    if (stations[i].target != 0) continue;
    const RigidTransform X_CT = chain.TargetInCamera(0, X_BF[i]);
    const std::string name = ImageName(0, stations[i].view, 0, scene_gen::CalibrationLight::kLaser);
    const cv::Mat img = Digital(c, dir, name, 2000003 * (i + 1));
    std::vector<Vector2d> samples;
    const auto profile = image_proc::ExtractStripe(img, ep);
    for (size_t u = 0; u < profile.size(); ++u)
      if (profile[u].valid) samples.emplace_back(static_cast<double>(u), profile[u].v);
    for (const Vector3d& p : calib::StripeOnTarget(chain.cameras[0], samples, X_CT))
      pts.push_back(p);
  }
  return pts;
}

// The normal's angle (deg) and the offset (um) at 150 mm from O on the true plane of the laser
// plane `est` against the probe's y_P = 0, both in one frame A, X_AP being the true probe in A.
std::pair<double, double> PlaneErrors(const calib::Plane& est, const RigidTransform& X_AP) {
  const calib::Plane truth(X_AP.linear() * Vector3d::UnitY(), X_AP.translation());
  const double normal =
      std::acos(std::min(1.0, std::abs(est.normal().dot(truth.normal())))) * 180 / M_PI;
  return {normal, 1000 * std::abs(est.signedDistance(X_AP * Vector3d(0, 0, 150)))};
}

// The laser plane's errors against the truth: `prefix`laser_plane.normal and .offset_at_150mm in
// camera 0's frame (estimated against true), and `prefix`laser_plane.flange.* in the flange frame
// through the estimated camera 0 on the flange X_FC0, the plane a scan triangulates with. The
// first's normal equals cam0.X_PC.rotation (X_PC is built from the plane, ProbeFrameFromPlane).
void ScorePlaneOf(const std::string& prefix,
                  const calib::Plane& plane_C0,
                  const RigidTransform& X_FC0,
                  const Probe& truth,
                  std::vector<Scored>* scores) {
  const calib::Plane plane_F(X_FC0.linear() * plane_C0.normal(),
                             X_FC0 * (-plane_C0.offset() * plane_C0.normal()));
  const auto [normal_C, offset_C] = PlaneErrors(plane_C0, truth.cameras[0].X_PC.inverse());
  Add(scores, prefix + "laser_plane.normal", 0, 0, "deg", normal_C);
  Add(scores, prefix + "laser_plane.offset_at_150mm", 0, 0, "um", offset_C);
  const auto [normal_F, offset_F] = PlaneErrors(plane_F, truth.X_FP);
  Add(scores, prefix + "laser_plane.flange.normal", 0, 0, "deg", normal_F);
  Add(scores, prefix + "laser_plane.flange.offset_at_150mm", 0, 0, "um", offset_F);
}

void ScorePlane(const calib::PlaneFit& fit,
                const RigidTransform& X_FC0,
                const Probe& truth,
                size_t points,
                std::vector<Scored>* scores) {
  ScorePlaneOf("", fit.plane, X_FC0, truth, scores);
  Add(scores,
      "laser_plane.points",
      static_cast<double>(fit.inliers),
      static_cast<double>(points),
      "");
  Add(scores, "laser_plane.fit_rms", 1000 * fit.rms_mm, 0, "um");
}

// Camera 1 in camera 0 from the views of the first target both cameras found: the
// refinement's start. Throws Error (source) with fewer than 3 such views.
RigidTransform StereoStart(const std::vector<CameraModel>& cams,
                           const std::vector<std::vector<Detections>>& det,
                           size_t stations,
                           const std::string& src) {
  std::vector<calib::TargetView> v0, v1;
  for (size_t i = 0; i < stations; ++i)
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
  return calib::StereoPose(cams[0], cams[1], v0, v1, &stereo_rms);
}

// The calibration file's contents: each camera's model, pose in the probe and RMS, and the tool.
calib::ProbeCalibration CalibrationOf(const Probe& truth,
                                      const std::vector<CameraModel>& cams,
                                      const std::vector<RigidTransform>& X_PC,
                                      const std::vector<double>& rms_px,
                                      const RigidTransform& X_FP) {
  calib::ProbeCalibration cal;
  cal.probe_id = ProbeIdentity(truth);
  cal.X_FP = X_FP;
  for (size_t k = 0; k < cams.size(); ++k) {
    calib::CameraCalibration cc;
    cc.name = truth.cameras[k].name;
    cc.width = truth.cameras[k].width;
    cc.height = truth.cameras[k].height;
    cc.K = cams[k].K();
    cc.distortion = cams[k].distortion;
    cc.X_PC = X_PC[k];
    cc.reprojection_rms_px = rms_px[k];
    cal.cameras.push_back(cc);
  }
  return cal;
}

}  // namespace

int CalibrationRenders(const CalibrateConfig& c) {
  POVSCAN_THROW_UNLESS(c.method == CalibrationMethod::kChessboard,
                       c.file.string() + " key 'method'",
                       "only method chessboard renders in shards (the sheet-of-light method is "
                       "one scan: run povscan calibrate on one machine)");
  return StationImages(PlanStations(c), static_cast<int>(c.scene.probe.cameras.size()));
}

namespace {

// The chessboard procedure (docs/calibration.md, steps 1-8) into `out`: scores, calibration.yaml.
// Returns its estimate as a sheet-of-light start (nullopt for a shard, which only renders).
std::optional<calib::SheetOfLightState> RunChessboard(const CalibrateConfig& c,
                                                      const fs::path& dir,
                                                      const CalibrateOptions& opt,
                                                      CalibrateSummary& out) {
  const Probe& truth = c.scene.probe;
  const int n_cam = static_cast<int>(truth.cameras.size());
  const std::string src = c.file.string();
  const std::vector<Station> stations = PlanStations(c);
  fs::create_directories(dir / "images");
  if (Noisy(c.scene.sensor)) fs::create_directories(dir / "sensor");

  out.images = RenderStations(c, stations, dir, opt);
  if (opt.shard) return std::nullopt;
  std::vector<std::vector<Detections>> det;
  const auto intr = ZhangIntrinsics(c, stations, dir, &det, &out.scores);
  std::vector<CameraModel> cams;
  for (int k = 0; k < n_cam; ++k) cams.push_back(calib::ModelOf(intr[k], truth.cameras[k]));
  out.views = static_cast<int>(Found(det[0][0]).size());
  const RigidTransform X_C0C1_pnp = StereoStart(cams, det, stations.size(), src);
  const RigidTransform true_C0C1 = truth.cameras[0].X_PC.inverse() * truth.cameras[1].X_PC;
  AddPose(&out.scores, "stereo.pnp.X_C0C1", X_C0C1_pnp, true_C0C1);
  // Hand-eye in closed form from camera 0's PnP poses of the first target.
  const RigidTransform X_BW =
      c.scene.robot ? c.scene.robot->X_WB.inverse() : RigidTransform::Identity();
  std::vector<RigidTransform> X_BF(stations.size()), X_BF0, X_CT0;
  for (size_t i = 0; i < stations.size(); ++i) {
    X_BF[i] = X_BW * stations[i].X_WP * truth.X_FP.inverse();
    if (stations[i].target == 0 && det[0][0][i]) {
      X_BF0.push_back(X_BF[i]);
      X_CT0.push_back(calib::TargetPose(cams[0], *det[0][0][i]));
    }
  }
  const RigidTransform true_FC0 = truth.X_FP * truth.cameras[0].X_PC;
  calib::RobotBundleProblem problem;
  problem.X_FC0 = ClosedFormHandEye(X_BF0, X_CT0, true_FC0, src, &out, &problem.X_BT);
  // Everything together with the robot's poses in the loop (calib/robot_bundle.h).
  problem.X_BF = X_BF;
  problem.cameras = cams;
  problem.X_C0C = {RigidTransform::Identity(), X_C0C1_pnp};
  for (int k = 0; k < n_cam; ++k) {
    problem.views.emplace_back(stations.size());
    for (size_t i = 0; i < stations.size(); ++i)
      if (stations[i].target == 0) problem.views[k][i] = det[0][k][i];
  }
  const calib::RobotBundleResult chain =
      calib::RefineWithRobotPoses(problem, c.bundle, src + " key 'bundle'");
  for (int k = 0; k < n_cam; ++k) {
    Add(&out.scores,
        Str("chain.", truth.cameras[k].name, ".reprojection_rms"),
        chain.rms_px[k],
        0,
        "px");
    // Without bundle.refine_intrinsics the intrinsics are Zhang's, with their own RMS.
    const double rms = c.bundle.refine_intrinsics ? chain.rms_px[k] : intr[k].rms_px;
    AddIntrinsics(
        &out.scores, truth.cameras[k].name + ".", chain.cameras[k], truth.cameras[k], rms);
  }
  const RigidTransform X_C0C1 = chain.X_C0C[1];
  AddPose(&out.scores, "stereo.X_C0C1", X_C0C1, true_C0C1);
  AddPose(&out.scores, "hand_eye.refined", chain.X_FC0, true_FC0);
  // The laser plane in camera 0.
  const auto pts = LaserPointsOnChain(c, stations, X_BF, chain, dir);
  const calib::PlaneFit fit = calib::FitPlane(pts, c.plane, src + " key 'laser_plane'");
  ScorePlane(fit, chain.X_FC0, truth, pts.size(), &out.scores);
  // The calibrated probe frame, the cameras in it and the tool.
  const RigidTransform X_PC0 = calib::ProbeFrameFromPlane(fit.plane, truth.cameras[0].X_PC);
  const RigidTransform X_PC1 = X_PC0 * X_C0C1;
  AddPose(&out.scores, truth.cameras[0].name + ".X_PC", X_PC0, truth.cameras[0].X_PC);
  AddPose(&out.scores, truth.cameras[1].name + ".X_PC", X_PC1, truth.cameras[1].X_PC);
  const RigidTransform X_FP = chain.X_FC0 * X_PC0.inverse();
  AddPose(&out.scores, "tool.X_FP", X_FP, truth.X_FP);
  std::vector<double> rms_px;
  for (int k = 0; k < n_cam; ++k)
    rms_px.push_back(c.bundle.refine_intrinsics ? chain.rms_px[k] : intr[k].rms_px);
  out.calibration = CalibrationOf(truth, chain.cameras, {X_PC0, X_PC1}, rms_px, X_FP);
  calib::WriteCalibration(out.calibration, dir / "calibration.yaml");
  calib::SheetOfLightState est;
  est.cameras = chain.cameras;
  est.X_FC = {chain.X_FC0, chain.X_FC0 * X_C0C1};
  est.plane_C0 = fit.plane;
  return est;
}

}  // namespace

namespace {

// The sheet-of-light method (calib/sheet_of_light.h) into `out`: the target's scan into
// DIR/sheet_of_light, the estimation from `chessboard` or the perturbed design, its figures
// (sheet_of_light.*) and calibration_sheet_of_light.yaml.
void RunSheetOfLight(const CalibrateConfig& c,
                     const fs::path& dir,
                     const CalibrateOptions& opt,
                     const std::optional<calib::SheetOfLightState>& chessboard,
                     CalibrateSummary& out) {
  const SheetOfLightConfig& sc = *c.sheet_of_light;
  const Probe& truth = c.scene.probe;
  const auto scan =
      ScanSheetOfLightTarget(c.scene, sc, dir / "sheet_of_light", opt.processes, opt.progress);
  out.images += scan.images;
  const calib::SheetOfLightState start = sc.start == SheetOfLightStart::kChessboard
                                             ? *chessboard
                                             : DesignStart(truth, sc.perturbation);
  const auto r = calib::CalibrateSheetOfLight(scan.profiles,
                                              sc.target.Triangles_W(),
                                              start,
                                              sc.estimation,
                                              c.file.string() + " key 'sheet_of_light'");
  const std::string p = "sheet_of_light.";
  const RigidTransform true_FC0 = truth.X_FP * truth.cameras[0].X_PC;
  ScorePlaneOf(p + "start.", start.plane_C0, start.X_FC[0], truth, &out.scores);
  AddPose(&out.scores, p + "start.hand_eye", start.X_FC[0], true_FC0);
  Add(&out.scores, p + "rms", 1000 * r.rms_mm, 0, "um");
  Add(&out.scores,
      p + "samples",
      static_cast<double>(r.samples),
      static_cast<double>(r.offered),
      "");
  Add(&out.scores, p + "rounds", r.rounds, 0, "");
  for (size_t k = 0; k < truth.cameras.size(); ++k) {
    const std::string cam = p + truth.cameras[k].name + ".";
    Add(&out.scores, cam + "rms", 1000 * r.camera_rms_mm[k], 0, "um");
    AddIntrinsics(&out.scores, cam, r.estimate.cameras[k], truth.cameras[k], std::nullopt);
  }
  ScorePlaneOf(p, r.estimate.plane_C0, r.estimate.X_FC[0], truth, &out.scores);
  AddPose(&out.scores, p + "hand_eye", r.estimate.X_FC[0], true_FC0);
  // The probe frame, the cameras in it and the tool, as the chessboard procedure defines them.
  const RigidTransform X_PC0 =
      calib::ProbeFrameFromPlane(r.estimate.plane_C0, truth.cameras[0].X_PC);
  std::vector<RigidTransform> X_PC;
  for (size_t k = 0; k < truth.cameras.size(); ++k) {
    X_PC.push_back(X_PC0 * r.estimate.X_FC[0].inverse() * r.estimate.X_FC[k]);
    AddPose(&out.scores, p + truth.cameras[k].name + ".X_PC", X_PC[k], truth.cameras[k].X_PC);
  }
  const RigidTransform X_FP = r.estimate.X_FC[0] * X_PC0.inverse();
  AddPose(&out.scores, p + "tool.X_FP", X_FP, truth.X_FP);
  // No reprojection error exists for this method: the file's reprojection_rms_px is 0.
  out.sheet_of_light = CalibrationOf(
      truth, r.estimate.cameras, X_PC, std::vector<double>(truth.cameras.size(), 0.0), X_FP);
  out.sheet_of_light_rms_mm = r.rms_mm;
  calib::WriteCalibration(*out.sheet_of_light, dir / "calibration_sheet_of_light.yaml");
}

}  // namespace

CalibrateSummary RunCalibration(const CalibrateConfig& c,
                                const fs::path& dir,
                                const CalibrateOptions& opt) {
  POVSCAN_THROW_UNLESS(!opt.shard || c.method == CalibrationMethod::kChessboard,
                       "--shard",
                       "only method chessboard renders in shards (the sheet-of-light method is "
                       "one scan)");
  CalibrateSummary out;
  std::optional<calib::SheetOfLightState> chessboard;
  if (c.method != CalibrationMethod::kSheetOfLight) {
    chessboard = RunChessboard(c, dir, opt, out);
    if (opt.shard) return out;
  }
  fs::create_directories(dir);
  if (c.sheet_of_light) RunSheetOfLight(c, dir, opt, chessboard, out);
  WriteReports(c, out, dir);
  return out;
}

Probe CalibratedProbe(const SceneConfig& config, const fs::path& file) {
  return calib::ProbeFromCalibration(config.probe, calib::ReadCalibration(file), file.string());
}

}  // namespace povscan::pipeline
