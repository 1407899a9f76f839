#include "machining/drop_cutter.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::machining {

DropCutter::DropCutter(const HeightGrid& surface, const Tool& tool)
    : surface_(surface), tool_(tool) {
  POVSCAN_THROW_UNLESS(tool.diameter > 0, "tool", "diameter must be > 0, got ", tool.diameter);
}

namespace {

// Distance from a to the interval [lo, hi] (0 inside).
double GapTo(double a, double lo, double hi) { return a < lo ? lo - a : (a > hi ? a - hi : 0.0); }

// How far the tip sits above a column's top at horizontal distance d (d <= R) from the axis.
double Lift(const Tool& tool, double d2) {
  const double r = tool.Radius();
  return tool.type == ToolType::kFlat ? 0.0 : std::sqrt(std::max(0.0, r * r - d2)) - r;
}

}  // namespace

double DropCutter::Drop(double x, double y) const {
  const HeightGrid& g = surface_;
  const double r = tool_.Radius(), r2 = r * r;
  const int i0 = g.ColumnOf(x - r), i1 = g.ColumnOf(x + r);
  const int j0 = g.RowOf(y - r), j1 = g.RowOf(y + r);
  double best = -1e300;
  for (int j = j0; j <= j1; ++j) {
    const double y_lo = g.origin.y() + j * g.cell;
    const double dy = GapTo(y, y_lo, y_lo + g.cell);
    if (dy > r) continue;
    for (int i = i0; i <= i1; ++i) {
      const double x_lo = g.origin.x() + i * g.cell;
      const double dx = GapTo(x, x_lo, x_lo + g.cell);
      const double d2 = dx * dx + dy * dy;
      if (d2 > r2) continue;
      best = std::max(best, g.Clamped(i, j) + Lift(tool_, d2));
    }
  }
  return best;
}

HeightGrid DropCutter::Envelope(int threads) const {
  const HeightGrid& g = surface_;
  const double r = tool_.Radius(), r2 = r * r;
  // At a cell centre the column (i + di, j + dj) lies max(0, |di| c - c/2) away along x.
  struct Offset {
    int di, dj;
    float lift;
  };
  std::vector<Offset> kernel;
  const int n = static_cast<int>(std::ceil(r / g.cell + 0.5));
  for (int dj = -n; dj <= n; ++dj)
    for (int di = -n; di <= n; ++di) {
      const double dx = std::max(0.0, (std::abs(di) - 0.5) * g.cell);
      const double dy = std::max(0.0, (std::abs(dj) - 0.5) * g.cell);
      const double d2 = dx * dx + dy * dy;
      if (d2 <= r2) kernel.push_back({di, dj, static_cast<float>(Lift(tool_, d2))});
    }
  HeightGrid out = g;
  ParallelRows(g.ny, threads, [&](int j) {
    const bool inner_j = j - n >= 0 && j + n < g.ny;
    for (int i = 0; i < g.nx; ++i) {
      float best = -1e30f;
      if (inner_j && i - n >= 0 && i + n < g.nx) {
        const float* base = &g.z[g.Index(i, j)];
        for (const Offset& o : kernel)
          best = std::max(best, base[static_cast<ptrdiff_t>(o.dj) * g.nx + o.di] + o.lift);
      } else {
        for (const Offset& o : kernel)
          best = std::max(best, g.Clamped(i + o.di, j + o.dj) + o.lift);
      }
      out.At(i, j) = best;
    }
  });
  return out;
}

}  // namespace povscan::machining
