#include "machining/stock_sim.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

namespace povscan::machining {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

double LowestOver(const Tool& tool,
                  const Eigen::Vector3d& a,
                  const Eigen::Vector3d& b,
                  const Eigen::Vector2d& q) {
  const double r = tool.Radius();
  const Eigen::Vector2d d = b.head<2>() - a.head<2>();
  const double len = d.norm();
  const bool ball = tool.type == ToolType::kBall;
  if (len < 1e-12) {  // a vertical move
    const double d2 = (q - a.head<2>()).squaredNorm();
    if (d2 > r * r) return kInf;
    const double z = std::min(a.z(), b.z());
    return ball ? z + r - std::sqrt(r * r - d2) : z;
  }
  const Eigen::Vector2d u = d / len;
  const Eigen::Vector2d w = q - a.head<2>();
  const double s_q = w.dot(u);
  const double p = std::abs(w.x() * u.y() - w.y() * u.x());
  if (p > r) return kInf;
  const double rp = std::sqrt(r * r - p * p);
  const double lo = std::max(0.0, s_q - rp), hi = std::min(len, s_q + rp);
  if (lo > hi) return kInf;
  const double m = (b.z() - a.z()) / len;
  if (!ball) return a.z() + m * (m > 0 ? lo : hi);
  const double s = std::clamp(s_q - m * rp / std::sqrt(1 + m * m), lo, hi);
  const double t = s - s_q;
  return a.z() + m * s + r - std::sqrt(std::max(0.0, rp * rp - t * t));
}

SweepStats SweepTool(const std::vector<Move>& moves,
                     const Tool& tool,
                     const Eigen::Vector3d& start,
                     HeightGrid* stock,
                     int threads) {
  SweepStats st;
  st.moves = static_cast<int64_t>(moves.size());
  HeightGrid& g = *stock;
  const double r = tool.Radius();
  const int bands = std::max(
      1,
      std::min(g.ny,
               threads > 0
                   ? threads
                   : 2 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))));
  std::mutex mutex;
  ParallelRows(bands, threads, [&](int band) {
    const int row_lo = band * g.ny / bands, row_hi = (band + 1) * g.ny / bands;
    SweepStats local;
    Eigen::Vector3d from = start;
    for (const Move& mv : moves) {
      const Eigen::Vector3d& to = mv.p;
      const int j0 = std::max(row_lo, g.RowOf(std::min(from.y(), to.y()) - r));
      const int j1 = std::min(row_hi - 1, g.RowOf(std::max(from.y(), to.y()) + r));
      const int i0 = std::max(0, g.ColumnOf(std::min(from.x(), to.x()) - r));
      const int i1 = std::min(g.nx - 1, g.ColumnOf(std::max(from.x(), to.x()) + r));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          const double low = LowestOver(tool, from, to, g.Centre(i, j));
          float& z = g.At(i, j);
          if (low >= z) continue;
          if (mv.rapid && z - low > 1e-4) {
            ++local.rapid_cuts;
            local.rapid_cut_depth_mm = std::max(local.rapid_cut_depth_mm, z - low);
          }
          local.removed_mm3 += (z - low) * g.CellArea();
          z = static_cast<float>(low);
        }
      from = to;
    }
    std::lock_guard<std::mutex> lock(mutex);
    st.rapid_cuts += local.rapid_cuts;
    st.rapid_cut_depth_mm = std::max(st.rapid_cut_depth_mm, local.rapid_cut_depth_mm);
    st.removed_mm3 += local.removed_mm3;
  });
  return st;
}

}  // namespace povscan::machining
