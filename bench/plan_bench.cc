// Times the adaptive planner on a scene: the whole `povscan plan --strategy adaptive` (stage 1
// predicted on the exact geometry, supplementary passes, stage 2), and stage 2 alone on the exact
// geometry as its model (the candidates' prediction and the cover search).
//
// Usage: plan_bench [CONFIG] [REPEATS]   (default: examples/multi_wall_mould.yaml, 3)

#include <chrono>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <thread>

#include "core/error.h"
#include "pipeline/adaptive_job.h"
#include "pipeline/scan_job.h"
#include "planner/adaptive.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace povscan;
  using Clock = std::chrono::steady_clock;
  const fs::path config =
      argc > 1 ? argv[1] : fs::path(POVSCAN_SOURCE_DIR) / "examples/multi_wall_mould.yaml";
  const int repeats = argc > 2 ? std::stoi(argv[2]) : 3;
  auto seconds = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  try {
    const auto cfg = pipeline::LoadSceneConfig(config);
    const RayCaster truth(cfg.workpiece);
    const auto [z_top, z_low] = pipeline::RegionHeights(cfg, truth);
    const planner::PlanningContext ctx = planner::MakeContext(
        cfg.probe, cfg.scan, cfg.adaptive, z_top, z_low, cfg.coverage.tolerance_mm);
    const fs::path dir = fs::temp_directory_path() / "povscan_plan_bench";
    double whole = 1e300, search = 1e300;
    planner::CoverPlan plan;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = Clock::now();
      pipeline::PlanOnly(cfg, robot::ScanPattern::kAdaptive, dir);
      whole = std::min(whole, seconds(t0));
      t0 = Clock::now();
      plan = planner::PlanStage2(truth, ctx, nullptr);
      search = std::min(search, seconds(t0));
    }
    std::cout << std::fixed << std::setprecision(3) << "config: " << config << "\n"
              << "povscan plan --strategy adaptive: " << whole << " s (best of " << repeats
              << ")\nstage 2 on the exact geometry: " << search << " s for " << plan.candidates
              << " candidates on " << std::thread::hardware_concurrency() << " threads -> "
              << plan.passes.size() << " passes, " << plan.predicted_time_s << " s of scan\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "plan_bench: " << e.what() << "\n";
    return 2;
  }
}
