// Renders the same frames of a scan two ways and prints both wall times and their ratio:
//   baseline: one povray process at a time, full frame, povray's own threads (all cores);
//   povscan:  the window of interest only, many single-threaded processes at once (the default).
// Also prints how much of a povray process's wall time is spent on a CPU.
//
// Usage: render_bench [CONFIG] [FRAMES]   (default: examples/step_block.yaml, 24 frames)

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <thread>

#include "core/error.h"
#include "pipeline/scan_job.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace povscan;
  const fs::path config =
      argc > 1 ? argv[1] : fs::path(POVSCAN_SOURCE_DIR) / "examples/step_block.yaml";
  const int frames = argc > 2 ? std::stoi(argv[2]) : 24;
  try {
    const auto cfg = pipeline::LoadSceneConfig(config);
    const fs::path root = fs::temp_directory_path() / "povscan_render_bench";
    fs::remove_all(root);

    pipeline::ScanOptions base;
    base.progress = false;
    base.max_frames = frames;
    base.full_frame = true;
    base.processes = 1;
    base.threads = 0;
    const auto a = pipeline::RenderScan(cfg, root / "baseline", base);

    pipeline::ScanOptions ours;
    ours.progress = false;
    ours.max_frames = frames;
    const auto b = pipeline::RenderScan(cfg, root / "povscan", ours);

    std::cout << std::fixed << std::setprecision(2) << "config: " << config << "\n"
              << "images: " << a.images << " (" << frames << " frames x 2 cameras, "
              << cfg.probe.cameras[0].width << "x" << cfg.probe.cameras[0].height << ")\n"
              << "baseline (1 process, full frame, all threads): " << a.stats.wall_s << " s, "
              << a.images / a.stats.wall_s << " images/s; povray CPU/wall " << a.stats.Utilisation()
              << "\n"
              << "povscan (" << scene_gen::DefaultProcesses() << " processes x 1 thread, rows "
              << b.window.rows[0][0] << "-" << b.window.rows[0][1] << "): " << b.stats.wall_s
              << " s, " << b.images / b.stats.wall_s << " images/s; povray CPU/wall "
              << b.stats.Utilisation() << "\n"
              << "ratio (baseline / povscan): " << a.stats.wall_s / b.stats.wall_s << "\n"
              << "cores: " << std::thread::hardware_concurrency() << "\n";
    fs::remove_all(root);
  } catch (const Error& e) {
    std::cerr << "render_bench: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
