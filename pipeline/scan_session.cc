#include "pipeline/scan_session.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/system_reason.h"
#include "pipeline/files.h"
#include "scene_gen/povray_runner.h"

namespace povscan {

// nlohmann-json conversions, found by argument-dependent lookup.
void to_json(nlohmann::ordered_json& j, const VPlusLocation& l) {
  j = {l.x, l.y, l.z, l.yaw, l.pitch, l.roll};
}
void from_json(const nlohmann::ordered_json& j, VPlusLocation& l) {
  if (!j.is_array() || j.size() != 6)
    throw nlohmann::ordered_json::other_error::create(501, "a V+ location is 6 numbers", &j);
  l = {j[0].get<double>(),
       j[1].get<double>(),
       j[2].get<double>(),
       j[3].get<double>(),
       j[4].get<double>(),
       j[5].get<double>()};
}

namespace robot {
void to_json(nlohmann::ordered_json& j, const ClearanceReport& c) {
  j = {{"min_mm", c.closest.distance_mm},
       {"body", c.closest.body},
       {"obstacle", c.closest.obstacle},
       {"time_s", c.time_s},
       {"frame", c.frame},
       {"margin_mm", c.margin_mm},
       {"poses_checked", c.poses_checked}};
}
void from_json(const nlohmann::ordered_json& j, ClearanceReport& c) {
  j.at("min_mm").get_to(c.closest.distance_mm);
  j.at("body").get_to(c.closest.body);
  j.at("obstacle").get_to(c.closest.obstacle);
  j.at("time_s").get_to(c.time_s);
  j.at("frame").get_to(c.frame);
  j.at("margin_mm").get_to(c.margin_mm);
  j.at("poses_checked").get_to(c.poses_checked);
}
}  // namespace robot

namespace planner {
void to_json(nlohmann::ordered_json& j, const SensorWindow& w) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const auto& r : w.rows) rows.push_back({r[0], r[1]});
  j = {{"depth_mm", {w.depth_near_mm, w.depth_far_mm}},
       {"rows", rows},
       {"max_rows", w.max_rows},
       {"max_frame_rate_hz", w.max_frame_rate_hz}};
}
void from_json(const nlohmann::ordered_json& j, SensorWindow& w) {
  j.at("depth_mm").at(0).get_to(w.depth_near_mm);
  j.at("depth_mm").at(1).get_to(w.depth_far_mm);
  for (const auto& r : j.at("rows")) w.rows.push_back({r.at(0).get<int>(), r.at(1).get<int>()});
  j.at("max_rows").get_to(w.max_rows);
  j.at("max_frame_rate_hz").get_to(w.max_frame_rate_hz);
}

}  // namespace planner

namespace pipeline {

using json = nlohmann::ordered_json;

const EnumNames<PoseSource>& PoseSourceNames() {
  static const EnumNames<PoseSource> names = {{"planned", PoseSource::kPlanned},
                                              {"latched", PoseSource::kLatched}};
  return names;
}

namespace {

// An enum as its name, read back strictly.
template <typename E>
json EnumJson(const EnumNames<E>& names, E v) {
  return NameOf(names, v);
}
template <typename E>
E EnumFrom(const EnumNames<E>& names, const json& j) {
  E v{};
  if (!ParseName(names, j.get<std::string>(), &v))
    throw json::other_error::create(
        501, "'" + j.get<std::string>() + "' is not one of " + ListNames(names), &j);
  return v;
}

}  // namespace

// One conversion pair per struct, found by argument-dependent lookup.
void to_json(json& j, const SettingUse& u) {
  j = {{"key", u.key}, {"given", u.given}, {"used", u.used}, {"note", u.note}};
}
void from_json(const json& j, SettingUse& u) {
  j.at("key").get_to(u.key);
  j.at("given").get_to(u.given);
  j.at("used").get_to(u.used);
  j.at("note").get_to(u.note);
}

void to_json(json& j, const UsedSettings& u) {
  j = {{"extractor", EnumJson(image_proc::MethodNames(), u.extractor)},
       {"extractor_plugin", u.extractor_plugin},
       {"max_frames", u.max_frames},
       {"poses", EnumJson(PoseSourceNames(), u.poses)},
       {"full_frame", u.full_frame},
       {"ground_truth", u.ground_truth},
       {"robust", u.robust},
       {"coverage", u.coverage},
       {"overview_every", u.overview_every},
       {"calibration", u.calibration.string()}};
}
void from_json(const json& j, UsedSettings& u) {
  u.extractor = EnumFrom(image_proc::MethodNames(), j.at("extractor"));
  // Absent in folders written before plug-ins existed: none.
  u.extractor_plugin = j.value("extractor_plugin", std::string());
  j.at("max_frames").get_to(u.max_frames);
  u.poses = EnumFrom(PoseSourceNames(), j.at("poses"));
  j.at("full_frame").get_to(u.full_frame);
  j.at("ground_truth").get_to(u.ground_truth);
  // Absent in folders written before the robust reconstruction: its default, on.
  u.robust = j.value("robust", true);
  j.at("coverage").get_to(u.coverage);
  j.at("overview_every").get_to(u.overview_every);
  // Absent in folders written before calibration existed: the true probe.
  u.calibration = j.contains("calibration") ? j.at("calibration").get<std::string>() : "";
}

void to_json(json& j, const SessionFrame& f) {
  j = {{"index", f.index},
       {"time_s", f.time_s},
       {"pass", f.pass},
       {"table_deg", f.table_deg},
       {"T", f.location_T},
       {"W", f.location_W}};
}
void from_json(const json& j, SessionFrame& f) {
  j.at("index").get_to(f.index);
  j.at("time_s").get_to(f.time_s);
  j.at("pass").get_to(f.pass);
  j.at("table_deg").get_to(f.table_deg);
  j.at("T").get_to(f.location_T);
  j.at("W").get_to(f.location_W);
}

void to_json(json& j, const SessionImage& i) {
  j = {{"frame", i.frame},
       {"camera", i.camera},
       {"file", i.file},
       {"scene", i.scene},
       {"rows", {i.first_row, i.last_row}}};
}
void from_json(const json& j, SessionImage& i) {
  j.at("frame").get_to(i.frame);
  j.at("camera").get_to(i.camera);
  j.at("file").get_to(i.file);
  j.at("scene").get_to(i.scene);
  j.at("rows").at(0).get_to(i.first_row);
  j.at("rows").at(1).get_to(i.last_row);
}

void to_json(json& j, const RenderFigures& r) {
  j = {{"wall_s", r.wall_s},
       {"rendered", r.rendered},
       {"reused", r.reused},
       {"processes", r.processes},
       {"cpu_s", r.cpu_s},
       {"utilisation", r.utilisation},
       {"floor_s", r.floor_s},
       {"overview_images", r.overview_images}};
}
void from_json(const json& j, RenderFigures& r) {
  j.at("wall_s").get_to(r.wall_s);
  j.at("rendered").get_to(r.rendered);
  j.at("reused").get_to(r.reused);
  j.at("processes").get_to(r.processes);
  j.at("cpu_s").get_to(r.cpu_s);
  j.at("utilisation").get_to(r.utilisation);
  j.at("floor_s").get_to(r.floor_s);
  j.at("overview_images").get_to(r.overview_images);
}

void to_json(json& j, const ArmFigures& a) {
  j = {{"model", a.model},
       {"branch", a.branch},
       {"min_wrist_margin_deg", a.min_wrist_margin_deg},
       {"min_limit_margin_deg", a.min_limit_margin_deg}};
}
void from_json(const json& j, ArmFigures& a) {
  j.at("model").get_to(a.model);
  j.at("branch").get_to(a.branch);
  j.at("min_wrist_margin_deg").get_to(a.min_wrist_margin_deg);
  j.at("min_limit_margin_deg").get_to(a.min_limit_margin_deg);
}

void to_json(json& j, const LatchedFrame& f) {
  j = {{"ok", f.ok}, {"flag", f.flag}, {"T", f.location_T}};
}
void from_json(const json& j, LatchedFrame& f) {
  j.at("ok").get_to(f.ok);
  j.at("flag").get_to(f.flag);
  j.at("T").get_to(f.location_T);
}

void to_json(json& j, const SyncFigures& y) {
  j = {{"mode", EnumJson(sync::LatchModeNames(), y.mode)},
       {"interpolate", y.interpolate},
       {"triggers", y.triggers},
       {"latched", y.latched},
       {"overflows", y.overflows},
       {"packets", y.packets},
       {"gaps", y.gaps},
       {"fin", y.fin},
       {"frames_flagged", y.frames_flagged},
       {"report", y.report},
       {"frames", y.frames}};
}
void from_json(const json& j, SyncFigures& y) {
  y.mode = EnumFrom(sync::LatchModeNames(), j.at("mode"));
  j.at("interpolate").get_to(y.interpolate);
  j.at("triggers").get_to(y.triggers);
  j.at("latched").get_to(y.latched);
  j.at("overflows").get_to(y.overflows);
  j.at("packets").get_to(y.packets);
  j.at("gaps").get_to(y.gaps);
  j.at("fin").get_to(y.fin);
  j.at("frames_flagged").get_to(y.frames_flagged);
  j.at("report").get_to(y.report);
  j.at("frames").get_to(y.frames);
}

namespace {

json ToJson(const ScanSession& s) {
  json j;
  j["schema_version"] = ScanSession::kSchemaVersion;
  j["status"] = s.status;
  j["config"] = s.config.string();
  json inputs = json::array();
  for (const auto& [path, hash] : s.inputs)
    inputs.push_back({{"file", path.string()}, {"hash", hash}});
  j["inputs"] = inputs;
  j["settings"] = s.settings;
  j["used"] = s.used;
  j["window"] = s.window;
  j["plan"] = {{"frame_rate_hz", s.frame_rate_hz},
               {"passes", s.passes},
               {"path_length_mm", s.path_length_mm},
               {"scan_time_s", s.scan_time_s},
               {"line_width_mm", s.line_width_mm}};
  j["frames"] = s.frames;
  j["images"] = s.images;
  if (s.shard) j["shard"] = {{"index", s.shard->index}, {"count", s.shard->count}};
  j["render"] = s.render;
  if (s.provenance)
    j["provenance"] = {{"povray", s.provenance->povray},
                       {"templates", s.provenance->templates},
                       {"settings", s.provenance->settings}};
  if (s.robot) j["robot"] = *s.robot;
  j["clearance"] = s.clearance;
  j["clearance"]["arm_checked"] = s.arm_checked;
  if (s.sync) j["sync"] = *s.sync;
  j["notes"] = s.notes;
  return j;
}

ScanSession FromJson(const json& j) {
  ScanSession s;
  j.at("status").get_to(s.status);
  s.config = j.at("config").get<std::string>();
  for (const auto& i : j.at("inputs"))
    s.inputs.emplace_back(i.at("file").get<std::string>(), i.at("hash").get<std::string>());
  j.at("settings").get_to(s.settings);
  j.at("used").get_to(s.used);
  j.at("window").get_to(s.window);
  const json& p = j.at("plan");
  p.at("frame_rate_hz").get_to(s.frame_rate_hz);
  p.at("passes").get_to(s.passes);
  p.at("path_length_mm").get_to(s.path_length_mm);
  p.at("scan_time_s").get_to(s.scan_time_s);
  p.at("line_width_mm").get_to(s.line_width_mm);
  j.at("frames").get_to(s.frames);
  j.at("images").get_to(s.images);
  if (j.contains("shard"))
    s.shard = scene_gen::ShardSpec{j.at("shard").at("index").get<int>(),
                                   j.at("shard").at("count").get<int>()};
  j.at("render").get_to(s.render);
  if (j.contains("provenance")) {
    const json& p = j.at("provenance");
    s.provenance = scene_gen::ImageProvenance{"",
                                              p.at("povray").get<std::string>(),
                                              p.at("templates").get<std::string>(),
                                              p.at("settings").get<std::string>(),
                                              ""};
  }
  if (j.contains("robot")) s.robot = j.at("robot").get<ArmFigures>();
  j.at("clearance").get_to(s.clearance);
  j.at("clearance").at("arm_checked").get_to(s.arm_checked);
  if (j.contains("sync")) s.sync = j.at("sync").get<SyncFigures>();
  j.at("notes").get_to(s.notes);
  return s;
}

}  // namespace

RigidTransform ScanSession::UsedPose(int frame) const {
  if (used.poses == PoseSource::kLatched && sync) return sync->frames.at(frame).X_TP();
  return frames.at(frame).X_TP();
}

bool ScanSession::Usable(int frame) const {
  return used.poses != PoseSource::kLatched || !sync || sync->frames.at(frame).ok;
}

std::filesystem::path SessionFile(const std::filesystem::path& dir) { return dir / "session.json"; }

void WriteSession(const ScanSession& session, const std::filesystem::path& dir) {
  WriteFileAtomically(SessionFile(dir), ToJson(session).dump(1) + "\n");
}

ScanSession ReadSession(const std::filesystem::path& dir) {
  const auto file = SessionFile(dir);
  std::error_code ec;
  POVSCAN_THROW_UNLESS(std::filesystem::exists(file, ec),
                       dir.string(),
                       "no session.json here; run 'povscan render CONFIG -o DIR' first",
                       SystemReason(ec));
  json j;
  try {
    j = json::parse(ReadText(file));
  } catch (const json::exception& e) {
    throw Error(file.string(), Str("not a valid session file: ", e.what()));
  }
  const int version = j.value("schema_version", -1);
  POVSCAN_THROW_UNLESS(version == ScanSession::kSchemaVersion,
                       file.string(),
                       "schema_version ",
                       version,
                       " is not the ",
                       ScanSession::kSchemaVersion,
                       " this povscan reads; render the folder again");
  try {
    ScanSession s = FromJson(j);
    POVSCAN_THROW_UNLESS(
        !s.shard || (s.shard->count >= 1 && s.shard->index >= 0 && s.shard->index < s.shard->count),
        file.string(),
        "bad shard ",
        s.shard ? s.shard->Name() : "");
    const int frames = static_cast<int>(s.frames.size());
    const size_t held = s.shard ? s.shard->FramesOf(frames) : frames;
    POVSCAN_THROW_UNLESS(s.images.size() == held * s.window.rows.size(),
                         file.string(),
                         s.images.size(),
                         " images for ",
                         held,
                         " frames and ",
                         s.window.rows.size(),
                         " cameras");
    for (const auto& im : s.images)
      POVSCAN_THROW_UNLESS(im.frame >= 0 && im.frame < frames && s.HoldsFrame(im.frame),
                           file.string(),
                           "image ",
                           im.file,
                           " is of frame ",
                           im.frame,
                           ", which this folder does not hold");
    for (size_t i = 0; i < s.frames.size(); ++i)
      POVSCAN_THROW_UNLESS(s.frames[i].index == static_cast<int>(i),
                           file.string(),
                           "frame ",
                           i,
                           " has index ",
                           s.frames[i].index);
    POVSCAN_THROW_UNLESS(!s.sync || s.sync->frames.size() == s.frames.size(),
                         file.string(),
                         "sync lists ",
                         s.sync ? s.sync->frames.size() : 0,
                         " frames, not ",
                         s.frames.size());
    return s;
  } catch (const json::exception& e) {
    throw Error(file.string(), Str("bad session field: ", e.what()));
  }
}

std::string PlanDifference(const ScanSession& a, const ScanSession& b) {
  const json ja = ToJson(a), jb = ToJson(b);
  for (const char* key : {"config",
                          "inputs",
                          "used",
                          "window",
                          "plan",
                          "frames",
                          "robot",
                          "clearance",
                          "sync",
                          "notes"})
    if (ja.value(key, json()) != jb.value(key, json())) return key;
  return "";
}

void CheckInputsUnchanged(const ScanSession& s) {
  std::error_code ec;
  for (const auto& [path, hash] : s.inputs) {
    POVSCAN_THROW_UNLESS(std::filesystem::exists(path, ec),
                         path.string(),
                         "this input of the scan (",
                         s.config.string(),
                         ") no longer exists",
                         SystemReason(ec));
    POVSCAN_THROW_UNLESS(scene_gen::HashText(ReadText(path)) == hash,
                         path.string(),
                         "changed since the scan was planned; render the folder again");
  }
}

}  // namespace pipeline
}  // namespace povscan
