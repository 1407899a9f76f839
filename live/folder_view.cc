#include "live/folder_view.h"

#include <fstream>

#include "cloud/ply_io.h"
#include "cloud/scan_files.h"
#include "core/csv.h"
#include "core/error.h"
#include "live/live_observer.h"
#include "pipeline/html_report.h"
#include "pipeline/scan_session.h"

namespace povscan::live {
namespace fs = std::filesystem;

namespace {

// An adaptive scan's folder has passes, not a session: name them in the refusal.
void RequireSession(const fs::path& dir) {
  std::error_code ec;
  POVSCAN_THROW_UNLESS(fs::is_directory(dir, ec), dir.string(), "no such folder");
  if (fs::exists(pipeline::SessionFile(dir), ec)) return;
  std::string passes;
  for (const char* stage : {"stage1", "stage2"})
    if (fs::is_directory(dir / stage, ec))
      for (const auto& e : fs::directory_iterator(dir / stage, ec))
        if (fs::exists(pipeline::SessionFile(e.path()), ec))
          passes += (passes.empty() ? "" : ", ") + (fs::path(stage) / e.path().filename()).string();
  POVSCAN_THROW_UNLESS(passes.empty(),
                       dir.string(),
                       "an adaptive scan's folder: view one of its passes (",
                       passes,
                       ") or open its report.html");
  throw Error(dir.string(), "not a scan folder (no session.json); scan or render into it first");
}

nlohmann::json InfoOf(const pipeline::ScanSession& s) {
  try {
    return pipeline::ViewerInfo(pipeline::LoadSceneConfig(s.config));
  } catch (const Error&) {
    // The scene moved or changed: the probe is drawn with the paper's figures.
    nlohmann::json names = nlohmann::json::array();
    for (size_t k = 0; k < s.window.rows.size(); ++k)
      names.push_back("camera " + std::to_string(k));
    return {
        {"cameras", s.window.rows.size()}, {"camera_names", names}, {"robot", s.robot.has_value()}};
  }
}

// J1-J6 per frame from joints.csv; empty without it (or if it does not match the frames).
std::vector<std::array<double, 6>> ReadJoints(const fs::path& file, size_t frames) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  std::vector<std::array<double, 6>> q;
  for (const CsvRow& row : ReadCsv(file, "time_s,pass,tool_x_mm", 21)) {
    std::array<double, 6> j{};
    for (int k = 0; k < 6; ++k) j[k] = row.Number(14 + k);
    q.push_back(j);
  }
  return q.size() == frames ? q : std::vector<std::array<double, 6>>{};
}

// report.json, or null if it is missing or unreadable (the view then shows no figures from it).
nlohmann::json ReadReport(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

// The frames with their joints, and the images.
void LoadPath(const pipeline::ScanSession& s, const fs::path& dir, LiveState* state) {
  const auto joints = ReadJoints(dir / "joints.csv", s.frames.size());
  std::vector<PathFrame> frames;
  for (size_t i = 0; i < s.frames.size(); ++i)
    frames.push_back(PathFrameOf(s.frames[i], "view", joints.empty() ? nullptr : &joints[i]));
  state->AddFrames(frames);
  std::vector<ImageRef> images;
  for (const auto& im : s.images)
    images.push_back(
        {pipeline::ExtractorImage(dir, im), im.frame, im.camera, im.first_row, im.last_row});
  state->AddImages(images);
  state->SetImagesDone(static_cast<int>(images.size()));
}

// cloud.ply with its errors; counts each frame's points.
void LoadCloud(const fs::path& dir,
               LiveState* state,
               std::vector<int>* frame_points,
               FolderSummary* out) {
  std::error_code ec;
  if (!fs::exists(dir / "cloud.ply", ec)) return;
  const cloud::PointCloud cloud = cloud::ReadPly(dir / "cloud.ply");
  const std::vector<float> errors = cloud::ReadPointErrors(dir / "point_errors.f32");
  out->errors = errors.size() == cloud.size() && !cloud.empty();
  std::vector<double> e;
  if (out->errors) e.assign(errors.begin(), errors.end());
  std::vector<web::PointRecord> records;
  web::AppendRecords(cloud, e, 0, &records);
  state->AddPoints(records, -1);
  for (const auto& q : cloud)
    if (q.frame < frame_points->size()) ++(*frame_points)[q.frame];
  out->points = cloud.size();
}

// Every image's profile from profiles.csv.
void LoadProfiles(const pipeline::ScanSession& s,
                  const fs::path& dir,
                  LiveState* state,
                  std::vector<int> frame_points,
                  FolderSummary* out) {
  std::vector<web::ImageProfile> profiles;
  std::error_code ec;
  if (fs::exists(dir / "profiles.csv", ec)) {
    const int cameras = static_cast<int>(s.window.rows.size());
    for (const auto& stored : cloud::ReadProfiles(dir / "profiles.csv")) {
      const int id = stored.frame * cameras + stored.camera;
      if (id < 0 || id >= static_cast<int>(s.images.size())) continue;
      web::ImageProfile p = web::ProfileOf(stored);
      p.image = id;
      p.first_row = s.images[id].first_row;
      p.last_row = s.images[id].last_row;
      profiles.push_back(std::move(p));
    }
  }
  out->profiles = static_cast<int>(profiles.size());
  state->SetProfiles(std::move(profiles), std::move(frame_points));
}

// coverage.png with its share, report.json, and the notes of both the session and the report.
void LoadReport(const pipeline::ScanSession& s, const fs::path& dir, LiveState* state) {
  const nlohmann::json report = ReadReport(dir / "report.json");
  const bool have = report.is_object();
  std::error_code ec;
  if (fs::exists(dir / "coverage.png", ec)) {
    double fraction = 0;
    if (have && report.contains("coverage")) fraction = report["coverage"].value("fraction", 0.0);
    state->SetCoverageFile(dir / "coverage.png", fraction);
  }
  if (have) state->SetReportFile(dir / "report.json");
  for (const auto& n : s.notes) state->AddNote(n);
  if (have && report.contains("notes") && report["notes"].is_array())
    for (const auto& n : report["notes"])
      if (n.is_string()) state->AddNote(n.get<std::string>());
}

}  // namespace

FolderSummary LoadFolder(const fs::path& dir, LiveState* state) {
  RequireSession(dir);
  const pipeline::ScanSession s = pipeline::ReadSession(dir);
  nlohmann::json info = InfoOf(s);
  info["mode"] = "view";
  info["title"] = fs::absolute(dir).lexically_normal().filename().string();
  info["dir"] = fs::absolute(dir).string();
  state->SetInfo(info);
  LoadPath(s, dir, state);
  FolderSummary out;
  out.frames = static_cast<int>(s.frames.size());
  out.images = static_cast<int>(s.images.size());
  std::vector<int> frame_points(s.frames.size(), 0);
  LoadCloud(dir, state, &frame_points, &out);
  LoadProfiles(s, dir, state, std::move(frame_points), &out);
  LoadReport(s, dir, state);
  state->SetStatus("done", "view");
  return out;
}

}  // namespace povscan::live
