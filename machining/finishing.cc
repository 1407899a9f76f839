#include "machining/finishing.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "machining/drop_cutter.h"

namespace povscan::machining {

double ScallopHeight(double radius, double step_over) {
  const double h = step_over / 2;
  return radius - std::sqrt(radius * radius - h * h);
}

double ScallopMean(double radius, double step_over) {
  const double s = step_over, r = radius;
  return r - (1 / s) * ((s / 2) * std::sqrt(r * r - s * s / 4) + r * r * std::asin(s / (2 * r)));
}

namespace {

// Keeps the fewest points of (t, z) such that the polyline through them lies within [z, z + tol]
// at every dropped point (a cone of admissible slopes from each kept point).
std::vector<size_t> Thin(const std::vector<double>& t, const std::vector<double>& z, double tol) {
  std::vector<size_t> keep{0};
  size_t a = 0;
  while (a + 1 < t.size()) {
    double lo = -1e300, hi = 1e300;
    size_t b = a + 1;
    for (size_t m = a + 1; m < t.size(); ++m) {
      const double dt = t[m] - t[a];
      const double s = (z[m] - z[a]) / dt;
      if (s < lo || s > hi) break;  // the straight move to m would pass outside some band
      b = m;
      lo = std::max(lo, (z[m] - z[a]) / dt);
      hi = std::min(hi, (z[m] + tol - z[a]) / dt);
    }
    keep.push_back(b);
    a = b;
  }
  return keep;
}

// Feeds along the dropped points p (XY) with tips z, thinned.
void FeedAlong(const std::vector<Eigen::Vector2d>& p,
               const std::vector<double>& z,
               double feed,
               Toolpath* path) {
  std::vector<double> t(p.size());
  for (size_t k = 1; k < p.size(); ++k) t[k] = t[k - 1] + (p[k] - p[k - 1]).norm();
  for (size_t k : Thin(t, z, kNgcResolution)) path->Feed({p[k].x(), p[k].y(), z[k]}, feed);
}

}  // namespace

FinishingResult PlanFinishing(const ToolSurface& surface,
                              const FinishingParams& params,
                              const Eigen::AlignedBox2d& region,
                              double safe_z,
                              int64_t max_points,
                              int threads) {
  FinishingResult r;
  r.step_over = params.step_over;
  r.sample_step = params.sample_step > 0 ? params.sample_step : surface.z.cell;
  r.sample_step = std::min(r.sample_step, surface.z.cell);  // never coarser than a cell
  const Eigen::Vector2d size = region.sizes();
  const double lines = std::floor(size.y() / params.step_over + 1e-9) + 1;
  const double points = std::ceil(size.x() / r.sample_step - 1e-9) + 1;
  const double links = std::ceil(params.step_over / r.sample_step);
  POVSCAN_THROW_UNLESS(lines * (points + links) <= static_cast<double>(max_points),
                       "max_path_points",
                       "finishing needs ",
                       lines * (points + links),
                       " drop points (",
                       lines,
                       " lines of ",
                       points,
                       "), more than the limit of ",
                       max_points,
                       "; use a larger step_over or sample_step");
  r.lines = static_cast<int>(lines);
  r.points_per_line = static_cast<int>(points);
  r.x0 = region.min().x();
  r.y0 = region.min().y();
  const DropCutter cutter(surface.z, params.tool);
  auto x_at = [&](int m) { return std::min(r.x0 + m * r.sample_step, region.max().x()); };
  r.cl_z.assign(static_cast<size_t>(r.lines) * r.points_per_line, 0);
  r.over_hole.assign(r.cl_z.size(), 0);
  const HeightGrid& g = surface.z;
  const double rad = params.tool.Radius();
  ParallelRows(r.lines, threads, [&](int k) {
    const double y = r.y0 + k * params.step_over;
    for (int m = 0; m < r.points_per_line; ++m) {
      const size_t idx = static_cast<size_t>(k) * r.points_per_line + m;
      const double x = x_at(m);
      r.cl_z[idx] = static_cast<float>(cutter.Drop(x, y));
      for (int j = g.RowOf(y - rad); j <= g.RowOf(y + rad) && !r.over_hole[idx]; ++j)
        for (int i = g.ColumnOf(x - rad); i <= g.ColumnOf(x + rad); ++i)
          if (g.Contains(i, j) && surface.hole[g.Index(i, j)]) {
            r.over_hole[idx] = 1;
            break;
          }
    }
  });
  Toolpath& path = r.path;
  path.name = "finishing";
  path.tool = params.tool;
  path.spindle_speed = params.spindle_speed;
  path.safe_z = safe_z;
  for (int k = 0; k < r.lines; ++k) {
    const bool forward = k % 2 == 0;
    std::vector<Eigen::Vector2d> p;
    std::vector<double> z;
    for (int n = 0; n < r.points_per_line; ++n) {
      const int m = forward ? n : r.points_per_line - 1 - n;
      p.emplace_back(x_at(m), r.y0 + k * params.step_over);
      z.push_back(r.cl_z[static_cast<size_t>(k) * r.points_per_line + m]);
    }
    if (k == 0) {
      path.Rapid({p[0].x(), p[0].y(), safe_z});
      path.Enter({p[0].x(), p[0].y(), z[0]}, z[0] + 1, params.plunge_rate);
    } else {
      // The link from the previous line's end, along the region's edge, dropped like a line.
      std::vector<Eigen::Vector2d> lp;
      std::vector<double> lz;
      const Eigen::Vector2d from(p[0].x(), r.y0 + (k - 1) * params.step_over);
      const int n_link = static_cast<int>(links);
      for (int n = 0; n <= n_link; ++n) {
        const Eigen::Vector2d q = from + (p[0] - from) * (static_cast<double>(n) / n_link);
        lp.push_back(q);
        lz.push_back(n == 0 ? path.moves.back().p.z() : cutter.Drop(q.x(), q.y()));
      }
      lz.back() = z[0];
      FeedAlong(lp, lz, params.feed_rate, &path);
    }
    FeedAlong(p, z, params.feed_rate, &path);
  }
  path.Retract();
  return r;
}

}  // namespace povscan::machining
