#pragma once
// What the live page can ask for, in one thread-safe store: written by the scan's observer
// (live_observer.h) or loaded once from a finished folder (`povscan view`), read by the server's
// handler threads. Every method holds the lock only to copy a bounded amount, and nothing in it
// ever waits for a page, so a slow or absent browser cannot hold the scan back.
//
// Bounded by design: points are kept for display only up to `max_display_points` (beyond that
// every other one is dropped and the stride doubles; the PLY is written elsewhere and keeps them
// all); of the images only the newest profile per camera is kept during a scan; the coverage
// map is one set of flags, replaced as the scan proceeds.

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "planner/coverage.h"
#include "web/page_data.h"

namespace povscan::live {

/// One frame on the probe's path.
struct PathFrame {
  std::array<float, 3> p{};                     ///< Laser origin, mm, table frame.
  std::array<float, 9> R{};                     ///< Probe orientation, row-major.
  int pass{0};                                  ///< Pass (or turn) within its scan.
  double time_s{0};                             ///< Trigger time within its scan.
  int index{0};                                 ///< Frame index within its scan.
  std::string scan;                             ///< "scan", or an adaptive pass's name.
  std::optional<std::array<double, 6>> joints;  ///< J1-J6, degrees, with a robot.
};

/// One image the page may show.
struct ImageRef {
  std::filesystem::path file;     ///< What the extractor read.
  int frame{0}, camera{0};        ///< Frame index on the path, camera.
  int first_row{0}, last_row{0};  ///< Rows rendered.
};

/// The store. Writers and readers may be on any thread.
class LiveState {
 public:
  /// Keeps at most `max_display_points` points for display.
  explicit LiveState(size_t max_display_points = 2'000'000);

  // Writers.
  /// The viewer's figures (pipeline::ViewerInfo) plus the mode ("live" or "view") and a title.
  void SetInfo(nlohmann::json info);
  /// "waiting", "running", "done" or "failed", and the name of the scan running.
  void SetStatus(const std::string& status, const std::string& scan = "");
  /// Appends frames to the path; returns the index of the first.
  int AddFrames(const std::vector<PathFrame>& frames);
  /// Appends images; returns the index of the first.
  int AddImages(const std::vector<ImageRef>& images);
  /// One more image rendered.
  void CountRendered();
  /// Appends points (decimating for display when over the bound); `frame` is on the path.
  void AddPoints(const std::vector<web::PointRecord>& points, int frame);
  /// Images processed so far.
  void SetImagesDone(int done);
  /// The newest profile of its camera (during a scan; replaces the older one).
  void SetLatest(web::ImageProfile profile);
  /// Every image's profile (a finished scan); `frame_points` per frame.
  void SetProfiles(std::vector<web::ImageProfile> profiles, std::vector<int> frame_points);
  /// The coverage samples and their state (`step_mm` apart) and the covered share.
  void SetCoverage(const std::vector<planner::SurfaceSample>& samples, double step_mm);
  /// A coverage map already drawn (a finished scan's coverage.png) and its covered share.
  void SetCoverageFile(const std::filesystem::path& png, double fraction);
  /// A note (duplicates are ignored).
  void AddNote(const std::string& text);
  /// The report.json to serve.
  void SetReportFile(const std::filesystem::path& file);
  /// Wakes every waiting reader (the server stops).
  void WakeAll();

  // Readers.
  /// The viewer's figures.
  nlohmann::json Info() const;
  /// The state the page polls or is pushed: status, progress, current frame, latest images,
  /// display generation, coverage, notes.
  nlohmann::json StateJson() const;
  /// Every frame's laser origin and pass: {frames: [[x, y, z, pass], ...]}.
  nlohmann::json PathJson() const;
  /// Frame `index` on the path with its images and point count; nullopt outside the path.
  std::optional<nlohmann::json> FrameJson(int index) const;
  /// Display points [from, from + max) if `generation` is current (else from 0); writes the
  /// current total and generation.
  std::vector<web::PointRecord> Points(size_t from,
                                       size_t max,
                                       size_t* total,
                                       uint64_t* generation) const;
  /// Image `id`, or nullopt.
  std::optional<ImageRef> Image(int id) const;
  /// Image `id`'s profile (with its rows), or nullopt (not kept).
  std::optional<web::ImageProfile> Profile(int id) const;
  /// The newest profile of `camera`, or nullopt.
  std::optional<web::ImageProfile> Latest(int camera) const;
  /// The coverage map as PNG (drawn once per change), or empty without one.
  std::vector<uint8_t> CoveragePng() const;
  /// The report.json file, or empty.
  std::filesystem::path ReportFile() const;
  /// Waits up to `timeout` for a change after `version`, or until WakeAll; returns the version.
  uint64_t WaitForChange(uint64_t version, std::chrono::milliseconds timeout) const;
  /// The current version (it grows with every change).
  uint64_t Version() const;

 private:
  void Changed();  // under the lock

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  uint64_t version_{1};
  nlohmann::json info_;
  std::string status_{"waiting"}, scan_;
  std::vector<PathFrame> path_;
  uint64_t path_version_{0};
  std::vector<ImageRef> images_;
  int rendered_{0}, images_done_{0}, current_frame_{-1};
  size_t max_display_;
  std::vector<web::PointRecord> display_;
  size_t seen_{0}, stride_{1};
  uint64_t generation_{0};
  std::map<int, web::ImageProfile> profiles_;  ///< By image id.
  std::map<int, int> latest_;                  ///< Camera -> image id.
  std::vector<int> frame_points_;
  std::vector<planner::SurfaceSample> coverage_;
  double coverage_step_{0};
  double coverage_fraction_{0};
  uint64_t coverage_version_{0};
  std::filesystem::path coverage_file_, report_file_;
  mutable std::vector<uint8_t> coverage_png_;
  mutable uint64_t coverage_png_version_{0};
  std::vector<std::string> notes_;
  std::chrono::steady_clock::time_point t0_;
  bool woken_{false};
};

}  // namespace povscan::live
