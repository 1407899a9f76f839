// machining_bench: toolpath generation on a 200 x 200 mm depth map at 0.25 mm cells (#17's target:
// under 5 s on 2 cores). The map is synthetic: a plate with a pocket, a boss, a dome and a ramp,
// so that roughing has islands and finishing meets walls and slopes.
//   build/bench/machining_bench [THREADS] [REPEATS]
// Wall time is what the target is about; CPU time (all threads) is printed too, since a shared
// machine's load inflates the wall time.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "machining/depth_map.h"
#include "machining/finishing.h"
#include "machining/roughing.h"

using namespace povscan::machining;

namespace {

DepthMap SyntheticMap() {
  DepthMap m;
  m.height = HeightGrid::Over(
      {Eigen::Vector2d(-100, -100), Eigen::Vector2d(100, 100)}, 0.25, kNoHeight, "bench");
  m.count.assign(m.height.Size(), 1);
  for (int j = 0; j < m.height.ny; ++j)
    for (int i = 0; i < m.height.nx; ++i) {
      const Eigen::Vector2d c = m.height.Centre(i, j);
      double z = 30;
      if (std::abs(c.x() + 40) < 45 && std::abs(c.y()) < 60) z = 8;  // the pocket
      if ((c - Eigen::Vector2d(-40, 20)).norm() < 12) z = 24;        // a boss in it
      const double r = (c - Eigen::Vector2d(50, -40)).norm();
      if (r < 35) z = 30 + std::sqrt(35 * 35 - r * r) * 0.5;      // a dome
      if (c.x() > 20 && c.y() > 30) z = 30 - 0.2 * (c.y() - 30);  // a ramp
      m.height.At(i, j) = static_cast<float>(z);
    }
  return m;
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  const int threads = argc > 1 ? std::atoi(argv[1]) : 2;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  const DepthMap map = SyntheticMap();
  std::printf("map %d x %d cells of %.2f mm, %d threads\n",
              map.height.nx,
              map.height.ny,
              map.height.cell,
              threads);
  RoughingParams rough;  // 6 mm flat, 2 mm step-down, 2.4 mm step-over
  FinishingParams finish;
  finish.tool = {ToolType::kBall, 6, 2};
  finish.step_over = 0.5;
  double best = 1e300;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const ToolSurface s = MakeToolSurface(map, 1, "bench");
    const double t_surface = Seconds(t0);
    const auto t1 = std::chrono::steady_clock::now();
    const RoughingResult rr = PlanRoughing(s, rough, 0.3, 49, 54, 50'000'000, threads);
    const double t_rough = Seconds(t1);
    const auto t2 = std::chrono::steady_clock::now();
    const FinishingResult fr =
        PlanFinishing(s, finish, map.height.Extent(), 54, 50'000'000, threads);
    const double t_finish = Seconds(t2);
    const double total = Seconds(t0);
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    best = std::min(best, total);
    std::printf(
        "run %d: surface %.2f s, roughing %.2f s (%zu levels, %zu moves), finishing %.2f s "
        "(%d lines x %d drop points, %zu moves), total %.2f s wall, %.2f s CPU\n",
        r + 1,
        t_surface,
        t_rough,
        rr.levels.size(),
        rr.path.moves.size(),
        t_finish,
        fr.lines,
        fr.points_per_line,
        fr.path.moves.size(),
        total,
        cpu);
  }
  std::printf("best of %d: %.2f s (target: under 5 s on 2 cores)\n", repeats, best);
  return 0;
}
