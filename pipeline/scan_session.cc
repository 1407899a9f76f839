#include "pipeline/scan_session.h"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "pipeline/files.h"
#include "scene_gen/povray_runner.h"

namespace povscan {

// nlohmann-json conversions, found by argument-dependent lookup.
void to_json(nlohmann::json& j, const VPlusLocation& l) {
  j = {l.x, l.y, l.z, l.yaw, l.pitch, l.roll};
}
void from_json(const nlohmann::json& j, VPlusLocation& l) {
  if (!j.is_array() || j.size() != 6)
    throw nlohmann::json::other_error::create(501, "a V+ location is 6 numbers", &j);
  l = {j[0].get<double>(),
       j[1].get<double>(),
       j[2].get<double>(),
       j[3].get<double>(),
       j[4].get<double>(),
       j[5].get<double>()};
}

namespace robot {
void to_json(nlohmann::json& j, const ClearanceReport& c) {
  j = {{"min_mm", c.closest.distance_mm},
       {"body", c.closest.body},
       {"obstacle", c.closest.obstacle},
       {"time_s", c.time_s},
       {"frame", c.frame},
       {"margin_mm", c.margin_mm},
       {"poses_checked", c.poses_checked}};
}
void from_json(const nlohmann::json& j, ClearanceReport& c) {
  j.at("min_mm").get_to(c.closest.distance_mm);
  j.at("body").get_to(c.closest.body);
  j.at("obstacle").get_to(c.closest.obstacle);
  j.at("time_s").get_to(c.time_s);
  j.at("frame").get_to(c.frame);
  j.at("margin_mm").get_to(c.margin_mm);
  j.at("poses_checked").get_to(c.poses_checked);
}
}  // namespace robot

namespace pipeline {

using nlohmann::json;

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

json ToJson(const ScanSession& s) {
  json j;
  j["schema_version"] = ScanSession::kSchemaVersion;
  j["status"] = s.status;
  j["config"] = s.config.string();
  json inputs = json::array();
  for (const auto& [path, hash] : s.inputs)
    inputs.push_back({{"file", path.string()}, {"hash", hash}});
  j["inputs"] = inputs;
  json settings = json::array();
  for (const auto& u : s.settings)
    settings.push_back({{"key", u.key}, {"given", u.given}, {"used", u.used}, {"note", u.note}});
  j["settings"] = settings;
  const UsedSettings& u = s.used;
  j["used"] = {{"extractor", EnumJson(image_proc::MethodNames(), u.extractor)},
               {"max_frames", u.max_frames},
               {"poses", EnumJson(PoseSourceNames(), u.poses)},
               {"full_frame", u.full_frame},
               {"ground_truth", u.ground_truth},
               {"coverage", u.coverage},
               {"overview_every", u.overview_every}};
  json rows = json::array();
  for (const auto& r : s.window.rows) rows.push_back({r[0], r[1]});
  j["window"] = {{"depth_mm", {s.window.depth_near_mm, s.window.depth_far_mm}},
                 {"rows", rows},
                 {"max_rows", s.window.max_rows},
                 {"max_frame_rate_hz", s.window.max_frame_rate_hz}};
  j["plan"] = {{"frame_rate_hz", s.frame_rate_hz},
               {"passes", s.passes},
               {"path_length_mm", s.path_length_mm},
               {"scan_time_s", s.scan_time_s},
               {"line_width_mm", s.line_width_mm}};
  json frames = json::array();
  for (const auto& f : s.frames)
    frames.push_back({{"index", f.index},
                      {"time_s", f.time_s},
                      {"pass", f.pass},
                      {"table_deg", f.table_deg},
                      {"T", f.location_T},
                      {"W", f.location_W}});
  j["frames"] = frames;
  json images = json::array();
  for (const auto& i : s.images)
    images.push_back({{"frame", i.frame},
                      {"camera", i.camera},
                      {"file", i.file},
                      {"scene", i.scene},
                      {"rows", {i.first_row, i.last_row}}});
  j["images"] = images;
  const RenderFigures& r = s.render;
  j["render"] = {{"wall_s", r.wall_s},
                 {"rendered", r.rendered},
                 {"reused", r.reused},
                 {"processes", r.processes},
                 {"cpu_s", r.cpu_s},
                 {"utilisation", r.utilisation},
                 {"floor_s", r.floor_s},
                 {"overview_images", r.overview_images}};
  if (s.robot)
    j["robot"] = {{"model", s.robot->model},
                  {"branch", s.robot->branch},
                  {"min_wrist_margin_deg", s.robot->min_wrist_margin_deg},
                  {"min_limit_margin_deg", s.robot->min_limit_margin_deg}};
  j["clearance"] = s.clearance;
  j["clearance"]["arm_checked"] = s.arm_checked;
  if (s.sync) {
    const SyncFigures& y = *s.sync;
    json poses = json::array();
    for (const auto& f : y.frames)
      poses.push_back({{"ok", f.ok}, {"flag", f.flag}, {"T", f.location_T}});
    j["sync"] = {{"mode", EnumJson(sync::LatchModeNames(), y.mode)},
                 {"interpolate", y.interpolate},
                 {"triggers", y.triggers},
                 {"latched", y.latched},
                 {"overflows", y.overflows},
                 {"packets", y.packets},
                 {"gaps", y.gaps},
                 {"fin", y.fin},
                 {"frames_flagged", y.frames_flagged},
                 {"report", y.report},
                 {"frames", poses}};
  }
  j["notes"] = s.notes;
  return j;
}

ScanSession FromJson(const json& j) {
  ScanSession s;
  j.at("status").get_to(s.status);
  s.config = j.at("config").get<std::string>();
  for (const auto& i : j.at("inputs"))
    s.inputs.emplace_back(i.at("file").get<std::string>(), i.at("hash").get<std::string>());
  for (const auto& u : j.at("settings"))
    s.settings.push_back({u.at("key").get<std::string>(),
                          u.at("given").get<std::string>(),
                          u.at("used").get<std::string>(),
                          u.at("note").get<std::string>()});
  const json& u = j.at("used");
  s.used.extractor = EnumFrom(image_proc::MethodNames(), u.at("extractor"));
  u.at("max_frames").get_to(s.used.max_frames);
  s.used.poses = EnumFrom(PoseSourceNames(), u.at("poses"));
  u.at("full_frame").get_to(s.used.full_frame);
  u.at("ground_truth").get_to(s.used.ground_truth);
  u.at("coverage").get_to(s.used.coverage);
  u.at("overview_every").get_to(s.used.overview_every);
  const json& w = j.at("window");
  s.window.depth_near_mm = w.at("depth_mm").at(0).get<double>();
  s.window.depth_far_mm = w.at("depth_mm").at(1).get<double>();
  for (const auto& r : w.at("rows"))
    s.window.rows.push_back({r.at(0).get<int>(), r.at(1).get<int>()});
  w.at("max_rows").get_to(s.window.max_rows);
  w.at("max_frame_rate_hz").get_to(s.window.max_frame_rate_hz);
  const json& p = j.at("plan");
  p.at("frame_rate_hz").get_to(s.frame_rate_hz);
  p.at("passes").get_to(s.passes);
  p.at("path_length_mm").get_to(s.path_length_mm);
  p.at("scan_time_s").get_to(s.scan_time_s);
  p.at("line_width_mm").get_to(s.line_width_mm);
  for (const auto& f : j.at("frames"))
    s.frames.push_back({f.at("index").get<int>(),
                        f.at("time_s").get<double>(),
                        f.at("pass").get<int>(),
                        f.at("table_deg").get<double>(),
                        f.at("T").get<VPlusLocation>(),
                        f.at("W").get<VPlusLocation>()});
  for (const auto& i : j.at("images"))
    s.images.push_back({i.at("frame").get<int>(),
                        i.at("camera").get<int>(),
                        i.at("file").get<std::string>(),
                        i.at("scene").get<std::string>(),
                        i.at("rows").at(0).get<int>(),
                        i.at("rows").at(1).get<int>()});
  const json& r = j.at("render");
  r.at("wall_s").get_to(s.render.wall_s);
  r.at("rendered").get_to(s.render.rendered);
  r.at("reused").get_to(s.render.reused);
  r.at("processes").get_to(s.render.processes);
  r.at("cpu_s").get_to(s.render.cpu_s);
  r.at("utilisation").get_to(s.render.utilisation);
  r.at("overview_images").get_to(s.render.overview_images);
  s.render.floor_s = r.value("floor_s", 0.0);
  if (j.contains("robot")) {
    const json& a = j.at("robot");
    s.robot = ArmFigures{a.at("model").get<std::string>(),
                         a.at("branch").get<std::string>(),
                         a.at("min_wrist_margin_deg").get<double>(),
                         a.at("min_limit_margin_deg").get<double>()};
  }
  j.at("clearance").get_to(s.clearance);
  j.at("clearance").at("arm_checked").get_to(s.arm_checked);
  if (j.contains("sync")) {
    const json& y = j.at("sync");
    SyncFigures f;
    f.mode = EnumFrom(sync::LatchModeNames(), y.at("mode"));
    y.at("interpolate").get_to(f.interpolate);
    y.at("triggers").get_to(f.triggers);
    y.at("latched").get_to(f.latched);
    y.at("overflows").get_to(f.overflows);
    y.at("packets").get_to(f.packets);
    y.at("gaps").get_to(f.gaps);
    y.at("fin").get_to(f.fin);
    y.at("frames_flagged").get_to(f.frames_flagged);
    y.at("report").get_to(f.report);
    for (const auto& p2 : y.at("frames"))
      f.frames.push_back({p2.at("ok").get<bool>(),
                          p2.at("flag").get<std::string>(),
                          p2.at("T").get<VPlusLocation>()});
    s.sync = std::move(f);
  }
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
  WriteTextAtomically(SessionFile(dir), ToJson(session).dump(1) + "\n");
}

ScanSession ReadSession(const std::filesystem::path& dir) {
  const auto file = SessionFile(dir);
  POVSCAN_THROW_UNLESS(std::filesystem::exists(file),
                       dir.string(),
                       "no session.json here; run 'povscan render CONFIG -o DIR' first");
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
    POVSCAN_THROW_UNLESS(s.images.size() == s.frames.size() * s.window.rows.size(),
                         file.string(),
                         s.images.size(),
                         " images for ",
                         s.frames.size(),
                         " frames and ",
                         s.window.rows.size(),
                         " cameras");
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

void CheckInputsUnchanged(const ScanSession& s) {
  for (const auto& [path, hash] : s.inputs) {
    POVSCAN_THROW_UNLESS(std::filesystem::exists(path),
                         path.string(),
                         "this input of the scan (",
                         s.config.string(),
                         ") no longer exists");
    POVSCAN_THROW_UNLESS(scene_gen::HashText(ReadText(path)) == hash,
                         path.string(),
                         "changed since the scan was planned; render the folder again");
  }
}

}  // namespace pipeline
}  // namespace povscan
