#include "live/folder_view.h"

#include <fstream>

#include "cloud/ply_io.h"
#include "cloud/scan_files.h"
#include "core/csv.h"
#include "core/error.h"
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

}  // namespace

FolderSummary LoadFolder(const fs::path& dir, LiveState* state) {
  RequireSession(dir);
  const pipeline::ScanSession s = pipeline::ReadSession(dir);
  FolderSummary out;
  nlohmann::json info = InfoOf(s);
  info["mode"] = "view";
  info["title"] = fs::absolute(dir).lexically_normal().filename().string();
  info["dir"] = fs::absolute(dir).string();
  state->SetInfo(info);
  const auto joints = ReadJoints(dir / "joints.csv", s.frames.size());
  std::vector<PathFrame> frames;
  for (size_t i = 0; i < s.frames.size(); ++i) {
    const auto& f = s.frames[i];
    const RigidTransform X = f.X_TP();
    PathFrame p;
    for (int k = 0; k < 3; ++k) p.p[k] = static_cast<float>(X.translation()[k]);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) p.R[3 * r + c] = static_cast<float>(X.linear()(r, c));
    p.pass = f.pass;
    p.time_s = f.time_s;
    p.index = f.index;
    p.scan = "view";
    if (!joints.empty()) p.joints = joints[i];
    frames.push_back(p);
  }
  state->AddFrames(frames);
  std::vector<ImageRef> images;
  for (const auto& im : s.images)
    images.push_back(
        {pipeline::ExtractorImage(dir, im), im.frame, im.camera, im.first_row, im.last_row});
  state->AddImages(images);
  state->SetImagesDone(static_cast<int>(images.size()));
  out.frames = static_cast<int>(frames.size());
  out.images = static_cast<int>(images.size());
  std::error_code ec;
  std::vector<int> frame_points(s.frames.size(), 0);
  if (fs::exists(dir / "cloud.ply", ec)) {
    const cloud::PointCloud cloud = cloud::ReadPly(dir / "cloud.ply");
    std::vector<float> errors = cloud::ReadPointErrors(dir / "point_errors.f32");
    out.errors = errors.size() == cloud.size() && !cloud.empty();
    std::vector<double> e(errors.begin(), errors.end());
    if (!out.errors) e.clear();
    std::vector<web::PointRecord> records;
    web::AppendRecords(cloud, e, 0, &records);
    state->AddPoints(records, -1);
    for (const auto& q : cloud)
      if (q.frame < frame_points.size()) ++frame_points[q.frame];
    out.points = cloud.size();
  }
  std::vector<web::ImageProfile> profiles;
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
  out.profiles = static_cast<int>(profiles.size());
  state->SetProfiles(std::move(profiles), std::move(frame_points));
  const nlohmann::json report = ReadReport(dir / "report.json");
  if (fs::exists(dir / "coverage.png", ec)) {
    double fraction = 0;
    if (report.is_object() && report.contains("coverage"))
      fraction = report["coverage"].value("fraction", 0.0);
    state->SetCoverageFile(dir / "coverage.png", fraction);
  }
  if (report.is_object()) state->SetReportFile(dir / "report.json");
  for (const auto& n : s.notes) state->AddNote(n);
  if (report.is_object() && report.contains("notes") && report["notes"].is_array())
    for (const auto& n : report["notes"])
      if (n.is_string()) state->AddNote(n.get<std::string>());
  state->SetStatus("done", "view");
  return out;
}

}  // namespace povscan::live
