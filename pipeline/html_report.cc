#include "pipeline/html_report.h"

#include <algorithm>
#include <set>

#include "cloud/scan_files.h"
#include "core/error.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

nlohmann::json ViewerInfo(const SceneConfig& c) {
  nlohmann::json names = nlohmann::json::array();
  for (const auto& cam : c.probe.cameras) names.push_back(cam.name);
  const FieldOfView fov = ComputeFieldOfView(c.probe, 0);
  return {{"cameras", c.probe.cameras.size()},
          {"camera_names", names},
          {"robot", c.robot.has_value()},
          {"laser",
           {{"near_mm", fov.near_mm},
            {"far_mm", fov.far_mm},
            {"width_near_mm", fov.width_near_mm},
            {"width_far_mm", fov.width_far_mm},
            {"fan_half_angle_deg", c.probe.laser.fan_half_angle_deg}}}};
}

std::vector<std::array<float, 4>> PathOf(const ScanSession& s) {
  std::vector<std::array<float, 4>> path;
  for (const auto& f : s.frames) {
    const Eigen::Vector3d p = f.X_TP().translation();
    path.push_back({float(p.x()), float(p.y()), float(p.z()), float(f.pass)});
  }
  return path;
}

fs::path ExtractorImage(const fs::path& dir, const SessionImage& info) {
  const fs::path render = dir / info.file;
  const fs::path sensor = dir / "sensor" / (render.stem().string() + ".tif");
  std::error_code ec;
  return fs::exists(sensor, ec) ? sensor : render;
}

std::vector<report::SampleImage> SampleImages(const ScanSession& s,
                                              const fs::path& dir,
                                              int frames,
                                              const std::string& label) {
  std::error_code ec;
  if (s.frames.empty() || !fs::exists(dir / "profiles.csv", ec)) return {};
  std::set<int> wanted;
  const int n = static_cast<int>(s.frames.size());
  for (int k = 1; k <= frames; ++k) wanted.insert(std::min(n - 1, k * n / (frames + 1)));
  const auto stored = cloud::ReadProfiles(dir / "profiles.csv",
                                          [&](int frame, int) { return wanted.count(frame) > 0; });
  std::vector<report::SampleImage> out;
  for (const auto& p : stored) {
    const auto it = std::find_if(s.images.begin(), s.images.end(), [&](const SessionImage& i) {
      return i.frame == p.frame && i.camera == p.camera;
    });
    if (it == s.images.end()) continue;
    report::SampleImage sample;
    sample.label =
        Str(label, "frame ", p.frame, " (pass ", s.frames[p.frame].pass, "), camera ", p.camera);
    sample.image = ExtractorImage(dir, *it);
    sample.profile = web::ProfileOf(p);
    sample.profile.image = static_cast<int>(it - s.images.begin());
    sample.profile.first_row = it->first_row;
    sample.profile.last_row = it->last_row;
    out.push_back(std::move(sample));
  }
  return out;
}

void WriteScanHtml(const SceneConfig& c, const ScanSession& s, const fs::path& dir) {
  report::ReportInput in;
  in.dir = dir;
  in.title = "povscan scan: " + c.file.stem().string();
  in.summary = Str("Scene ",
                   c.file.string(),
                   "; ",
                   s.frames.size(),
                   " frames, ",
                   s.images.size(),
                   " images, ",
                   s.passes,
                   " passes; folder ",
                   fs::absolute(dir).string(),
                   ".");
  in.figures = "report.json";
  in.plots = {"coverage.png"};
  std::error_code ec;
  if (fs::is_directory(dir / "overview", ec)) {
    std::vector<fs::path> pictures;
    for (const auto& e : fs::directory_iterator(dir / "overview", ec))
      if (e.path().extension() == ".png") pictures.push_back(e.path());
    std::sort(pictures.begin(), pictures.end());
    if (!pictures.empty()) in.plots.push_back(pictures[pictures.size() / 2]);
  }
  in.cloud = "cloud.ply";
  in.point_errors = "point_errors.f32";
  in.path = PathOf(s);
  in.samples = SampleImages(s, dir, 3);
  in.info = ViewerInfo(c);
  report::WriteHtmlReport(in);
}

void WriteAdaptiveHtml(const SceneConfig& c,
                       const fs::path& dir,
                       const std::vector<std::array<float, 4>>& path,
                       const std::vector<std::string>& pass_dirs) {
  report::ReportInput in;
  in.dir = dir;
  in.title = "povscan adaptive scan: " + c.file.stem().string();
  in.summary = Str("Scene ",
                   c.file.string(),
                   "; ",
                   pass_dirs.size(),
                   " passes (stage 1, supplementary, stage 2), each in its own folder; the cloud "
                   "is every pass merged, one best point per cell.");
  in.figures = "report.json";
  in.plots = {"height_map.png", "coverage.png"};
  in.cloud = "cloud.ply";
  in.point_errors = "point_errors.f32";
  in.path = path;
  in.info = ViewerInfo(c);
  // The first pass of each stage, one frame each.
  std::set<std::string> stages;
  for (const auto& name : pass_dirs) {
    const std::string stage = name.substr(0, name.find('_'));
    if (!stages.insert(stage).second) continue;
    std::error_code ec;
    if (!fs::exists(SessionFile(dir / name), ec)) continue;
    for (auto& sample : SampleImages(ReadSession(dir / name), dir / name, 1, name + ": "))
      in.samples.push_back(std::move(sample));
  }
  report::WriteHtmlReport(in);
}

void WriteCompareHtml(const SceneConfig& c,
                      const fs::path& dir,
                      const std::vector<std::string>& strategies,
                      const std::vector<std::string>& verdicts) {
  report::ReportInput in;
  in.dir = dir;
  in.title = "povscan compare-strategies: " + c.file.stem().string();
  in.summary = Str("Scene ",
                   c.file.string(),
                   ": every strategy scanned for real, each in its "
                   "own folder with its own report.");
  in.tables = {"strategies.csv"};
  in.notes = verdicts;
  for (const auto& name : strategies) {
    in.plots.push_back("coverage_" + name + ".png");
    in.links.emplace_back(name, name + "/report.html");
  }
  in.info = ViewerInfo(c);
  report::WriteHtmlReport(in);
}

}  // namespace povscan::pipeline
