// Renders the same images of a scan three ways, in one run, and sets them against POV-Ray's floor:
//   naive: one povray process at a time, the full frame, povray's own threads (all cores);
//   today: one povray process per image (window of interest, 8 single-threaded processes a core),
//          povscan's method before animation batches;
//   new:   povscan's default (animation batches, the light band, kProcessesPerCore a core).
// The floor is POV-Ray's own parse + trace time (its statistics output) over the cores: what no
// process layout can beat; it is measured on every NAIVE_EVERY-th image with one process a core,
// since under contention POV-Ray's timers count the waiting too. Prints images/s and the ratios
// new/naive and new/floor, and the load (the machine may be shared).
//
// Usage: render_bench [CONFIG] [FRAMES] [NAIVE_EVERY] [--sweep]
//   CONFIG       default examples/step_block.yaml
//   FRAMES       frames of its scan (default: all)
//   NAIVE_EVERY  the naive method renders every N-th image only (default 8): it is sequential, so
//                its images/s does not depend on how many it renders
//   --sweep      also time the new method at other processes per core and frames per process

#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

#include "core/error.h"
#include "pipeline/scan_job.h"
#include "scene_gen/povray_runner.h"

namespace {

namespace fs = std::filesystem;
using namespace povscan;

std::string Load() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// The jobs of the scan rendered in `from`, writing into `to` (scene files copied there).
std::vector<scene_gen::RenderJob> JobsLike(const std::vector<scene_gen::RenderJob>& from,
                                           const fs::path& to) {
  std::vector<scene_gen::RenderJob> jobs;
  fs::create_directories(to / "scenes");
  fs::copy_file(from.at(0).scene_file.parent_path() / "workpiece.inc",
                to / "scenes/workpiece.inc",
                fs::copy_options::overwrite_existing);
  for (scene_gen::RenderJob j : from) {
    j.scene_file = to / "scenes" / j.scene_file.filename();
    j.image_file = to / "images" / j.image_file.filename();
    jobs.push_back(std::move(j));
  }
  return jobs;
}

// The scan's image jobs, read back from what RenderScan wrote into `dir`.
// With band_rows, each image's rows are those it was rendered with (its provenance's +SR/+ER).
std::vector<scene_gen::RenderJob> ScanJobs(const pipeline::SceneConfig& cfg,
                                           const pipeline::RenderSummary& s,
                                           const fs::path& dir,
                                           bool band_rows) {
  std::vector<scene_gen::RenderJob> jobs;
  const auto dep = scene_gen::HashText(
      std::string(
          std::istreambuf_iterator<char>(std::ifstream(dir / "scenes/workpiece.inc").rdbuf()), {}) +
      scene_gen::TemplatesKey());
  for (int f = 0; f < s.frames; ++f)
    for (size_t k = 0; k < cfg.probe.cameras.size(); ++k) {
      char name[48];
      std::snprintf(name, sizeof(name), "f%06d_cam%zu", f, k);
      scene_gen::RenderJob j;
      j.scene_file = dir / "scenes" / (std::string(name) + ".pov");
      std::ifstream in(j.scene_file);
      j.scene_text.assign(std::istreambuf_iterator<char>(in), {});
      j.image_file = dir / "images" / (std::string(name) + ".png");
      j.width = cfg.probe.cameras[k].width;
      j.height = cfg.probe.cameras[k].height;
      j.first_row = s.window.rows[k][0];
      j.last_row = s.window.rows[k][1];
      j.dependency_key = dep;
      std::ifstream key(j.image_file.string() + ".key");
      const std::string prov(std::istreambuf_iterator<char>(key), {});
      const size_t sr = prov.find("+SR"), er = prov.find("+ER");
      if (band_rows && sr != std::string::npos && er != std::string::npos) {
        j.first_row = std::stoi(prov.substr(sr + 3)) - 1;
        j.last_row = std::stoi(prov.substr(er + 3)) - 1;
      }
      jobs.push_back(std::move(j));
    }
  return jobs;
}

void Print(const std::string& label, int images, const scene_gen::RenderStats& st) {
  std::cout << std::fixed << std::setprecision(2) << label << ": " << images << " images, "
            << st.wall_s << " s, " << images / st.wall_s << " images/s; povray CPU "
            << st.child_cpu_s << " s (" << 1000 * st.child_cpu_s / images
            << " ms an image), POV-Ray parse+trace " << st.povray_parse_s + st.povray_trace_s
            << " s, " << st.processes << " processes\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  bool sweep = false;
  std::erase_if(args, [&](const std::string& a) { return a == "--sweep" && (sweep = true); });
  const fs::path config = args.size() > 0
                              ? fs::path(args[0])
                              : fs::path(POVSCAN_SOURCE_DIR) / "examples/step_block.yaml";
  const int frames = args.size() > 1 ? std::stoi(args[1]) : 0;
  const int naive_every = args.size() > 2 ? std::max(1, std::stoi(args[2])) : 8;
  const int cores = std::max(1u, std::thread::hardware_concurrency());
  try {
    pipeline::SceneConfig cfg = pipeline::LoadSceneConfig(config);
    const fs::path root = fs::temp_directory_path() / "povscan_render_bench";
    fs::remove_all(root);
    std::cout << "config: " << config << "\ncores: " << cores << ", load before: " << Load()
              << "\n";

    // The scan's scenes and windows, rendered povscan's way: "new".
    pipeline::ScanOptions opt;
    opt.progress = false;
    if (frames > 0) opt.max_frames = frames;
    const auto s = pipeline::RenderScan(cfg, root / "new", opt);
    const std::vector<scene_gen::RenderJob> window_jobs = ScanJobs(cfg, s, root / "new", false);
    const std::vector<scene_gen::RenderJob> band_jobs = ScanJobs(cfg, s, root / "new", true);
    const int n = s.images;

    // "today": one process per image over the window of interest, 8 processes a core.
    scene_gen::RenderParams today = cfg.render;
    today.frames_per_process = 1;
    today.processes = 8 * cores;
    const auto t = scene_gen::RenderAll(JobsLike(window_jobs, root / "today"), today);

    // "naive": every naive_every-th image, one process at a time, full frame, all threads.
    std::vector<scene_gen::RenderJob> naive_jobs;
    for (size_t i = 0; i < window_jobs.size(); i += naive_every) {
      naive_jobs.push_back(window_jobs[i]);
      naive_jobs.back().first_row = 0;
      naive_jobs.back().last_row = -1;
    }
    scene_gen::RenderParams naive = cfg.render;
    naive.frames_per_process = 1;
    naive.processes = 1;
    naive.threads = 0;
    const auto nv = scene_gen::RenderAll(JobsLike(naive_jobs, root / "naive"), naive);

    // The floor: POV-Ray's own parse + trace times, measured without contention (one process a
    // core, so that its timers count its own work only) on the same subset of images, over the
    // window of interest and over the light band.
    auto floor_s = [&](const std::vector<scene_gen::RenderJob>& all, const std::string& name) {
      std::vector<scene_gen::RenderJob> subset;
      for (size_t i = 0; i < all.size(); i += naive_every) subset.push_back(all[i]);
      scene_gen::RenderParams p = cfg.render;
      p.processes = cores;
      const auto st = scene_gen::RenderAll(JobsLike(subset, root / name), p);
      return (st.povray_parse_s + st.povray_trace_s) / subset.size() * n / cores;
    };
    const double floor_window = floor_s(window_jobs, "floor_window");
    const double floor_new = floor_s(band_jobs, "floor_band");
    const double new_rate = n / s.stats.wall_s;
    const double naive_rate = naive_jobs.size() / nv.wall_s;
    std::cout << "images: " << n << " (" << s.frames << " frames x " << cfg.probe.cameras.size()
              << " cameras, " << cfg.probe.cameras[0].width << "x" << cfg.probe.cameras[0].height
              << ", window rows " << s.window.rows[0][0] << "-" << s.window.rows[0][1] << ")\n";
    Print("naive (1 process at a time, full frame, all threads; every " +
              std::to_string(naive_every) + "th image)",
          static_cast<int>(naive_jobs.size()),
          nv);
    Print("today (1 process per image, window of interest, " + std::to_string(8 * cores) +
              " processes)",
          n,
          t);
    Print("new (animation batches, light band, " + std::to_string(scene_gen::DefaultProcesses()) +
              " processes)",
          n,
          s.stats);
    std::cout << "floor, window of interest (POV-Ray's parse+trace CPU-seconds / " << cores
              << " cores, today's run): " << t.FloorS(cores) << " s, " << n / t.FloorS(cores)
              << " images/s\n"
              << "floor, light band (the new run): " << s.stats.FloorS(cores) << " s, "
              << n / s.stats.FloorS(cores) << " images/s\n"
              << "  cross-check, POV-Ray's parse+trace wall times without contention (one process "
                 "a core, every "
              << naive_every << "th image): window " << floor_window << " s, band " << floor_new
              << " s\n"
              << "new/naive: " << new_rate / naive_rate << " x the images/s\n"
              << "new/today: " << new_rate / (n / t.wall_s) << " x the images/s\n"
              << "new/floor: " << s.stats.wall_s / s.stats.FloorS(cores)
              << " x the light band's floor time (the window's floor: "
              << s.stats.wall_s / t.FloorS(cores) << ")\n"
              << "new, CPU-bound (povray CPU / cores): " << n / (s.stats.child_cpu_s / cores)
              << " images/s; today: " << n / (t.child_cpu_s / cores) << " images/s\n"
              << "images masked (light outside an image's band): " << s.stats.masked << "\n";
    if (sweep) {
      for (int per_core : {8, 16, 24, 32})
        for (int batch : {1, 8, 0}) {
          scene_gen::RenderParams p = cfg.render;
          p.processes = per_core * cores;
          p.frames_per_process = batch;
          const auto dir =
              root / ("sweep_" + std::to_string(per_core) + "_" + std::to_string(batch));
          const auto st = scene_gen::RenderAll(JobsLike(band_jobs, dir), p);
          Print("sweep (light band) " + std::to_string(per_core) + "/core, batch " +
                    (batch ? std::to_string(batch) : std::string("auto")),
                n,
                st);
          fs::remove_all(dir);
        }
    }
    std::cout << "load after: " << Load() << "\n";
    fs::remove_all(root);
  } catch (const Error& e) {
    std::cerr << "render_bench: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
