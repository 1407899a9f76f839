#include "machining/finishing.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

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

// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p,
                                  const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

ClDistance CompareCutterLocations(const FinishingResult& a,
                                  const FinishingResult& b,
                                  const std::vector<uint8_t>& use) {
  ClDistance d;
  const int n = a.points_per_line;
  auto at = [&](const FinishingResult& r, int k, int m) {
    return Eigen::Vector3d(std::min(r.x0 + m * r.sample_step, r.x1),
                           r.y0 + k * r.step_over,
                           r.cl_z[static_cast<size_t>(k) * n + m]);
  };
  double sum2 = 0;
  for (int k = 0; k < a.lines; ++k)
    for (int m = 0; m < n; ++m) {
      const size_t idx = static_cast<size_t>(k) * n + m;
      if (!use.empty() && !use[idx]) continue;
      const Eigen::Vector3d p = at(a, k, m);
      double best = std::abs(p.z() - b.cl_z[idx]);
      d.vertical_max_mm = std::max(d.vertical_max_mm, best);
      for (int kk = std::max(0, k - 1); kk < std::min(b.lines - 1, k + 1); ++kk)
        for (int mm = std::max(0, m - 4); mm < std::min(n - 1, m + 4); ++mm) {
          const Eigen::Vector3d q00 = at(b, kk, mm);
          const Eigen::Vector3d q10 = at(b, kk, mm + 1);
          const Eigen::Vector3d q01 = at(b, kk + 1, mm);
          const Eigen::Vector3d q11 = at(b, kk + 1, mm + 1);
          best = std::min(best, (ClosestOnTriangle(p, q00, q10, q11) - p).norm());
          best = std::min(best, (ClosestOnTriangle(p, q00, q11, q01) - p).norm());
        }
      if (best > d.max_mm) d.max_at = p.head<2>();
      d.max_mm = std::max(d.max_mm, best);
      sum2 += best * best;
      ++d.points;
    }
  if (d.points > 0) d.rms_mm = std::sqrt(sum2 / d.points);
  return d;
}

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
  r.x1 = region.max().x();
  const DropCutter cutter(surface.z, params.tool);
  auto x_at = [&](int m) { return std::min(r.x0 + m * r.sample_step, region.max().x()); };
  r.cl_z.assign(static_cast<size_t>(r.lines) * r.points_per_line, 0);
  r.over_hole.assign(r.cl_z.size(), 0);
  const HeightGrid& g = surface.z;
  // The cells whose drop the tool's footprint meets a hole at: the holes grown by the radius.
  cv::Mat hole(g.ny, g.nx, CV_8U, const_cast<uint8_t*>(surface.hole.data())), near_hole;
  const int n = static_cast<int>(std::ceil(params.tool.Radius() / g.cell)) + 1;
  cv::dilate(hole, near_hole, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * n + 1, 2 * n + 1}));
  ParallelRows(r.lines, threads, [&](int k) {
    const double y = r.y0 + k * params.step_over;
    for (int m = 0; m < r.points_per_line; ++m) {
      const size_t idx = static_cast<size_t>(k) * r.points_per_line + m;
      const double x = x_at(m);
      r.cl_z[idx] = static_cast<float>(cutter.Drop(x, y));
      const int i = std::clamp(g.ColumnOf(x), 0, g.nx - 1), j = std::clamp(g.RowOf(y), 0, g.ny - 1);
      r.over_hole[idx] = near_hole.at<uint8_t>(j, i);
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
      path.FeedAlong(lp, lz, params.feed_rate);
    }
    path.FeedAlong(p, z, params.feed_rate);
  }
  path.Retract();
  return r;
}

}  // namespace povscan::machining
