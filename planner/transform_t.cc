#include "planner/transform_t.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::planner {

Point2 TransformT(const Point2& O, const Point2& P) {
  const Point2 d = P - O;
  POVSCAN_THROW_UNLESS(
      d.norm() > 0, "transform T", "undefined at its centre (", O.transpose(), ")");
  const double alpha = std::atan2(d.x(), -d.y());  // atan((px - x0) / (y0 - py))
  return {O.x() + alpha, O.y() - d.norm()};
}

Point2 InverseTransformT(const Point2& O, const Point2& Pp) {
  const double alpha = Pp.x() - O.x(), rho = O.y() - Pp.y();
  return {O.x() + rho * std::sin(alpha), O.y() - rho * std::cos(alpha)};
}

std::vector<bool> VisibleFrom(const Point2& centre,
                              const std::vector<Point2>& profile,
                              double tol_mm) {
  std::vector<Point2> img;
  img.reserve(profile.size());
  for (const auto& p : profile) img.push_back(TransformT(centre, p));
  std::vector<bool> visible(profile.size(), true);
  for (size_t i = 0; i < profile.size(); ++i) {
    const double a = img[i].x(), rho = centre.y() - img[i].y();
    for (size_t k = 0; k + 1 < profile.size() && visible[i]; ++k) {
      if (k == i || k + 1 == i) continue;
      // The segment's image between its end points' alphas (a straight segment not through the
      // centre sweeps alpha monotonically); its rho at alpha a, from the segment itself.
      const double a0 = img[k].x(), a1 = img[k + 1].x();
      if (a < std::min(a0, a1) || a > std::max(a0, a1) || std::abs(a1 - a0) > M_PI) continue;
      // Intersect the ray from the centre at angle a with the segment.
      const Point2 dir(std::sin(a - centre.x()), -std::cos(a - centre.x()));
      const Point2 p0 = profile[k] - centre, p1 = profile[k + 1] - centre;
      const Point2 e = p1 - p0;
      const double den = dir.x() * e.y() - dir.y() * e.x();
      if (std::abs(den) < 1e-15) continue;
      const double s = (p0.x() * e.y() - p0.y() * e.x()) / den;  // distance along the ray
      if (s > 0 && s < rho - tol_mm) visible[i] = false;
    }
  }
  return visible;
}

std::vector<Point2> SideCrossings(const Point2& apex,
                                  double alpha,
                                  const std::vector<Point2>& profile) {
  std::vector<std::pair<double, Point2>> hits;  // (rho, point)
  const double x_side = apex.x() + alpha;       // the side's vertical line in T's image
  for (size_t k = 0; k + 1 < profile.size(); ++k) {
    const Point2 a = TransformT(apex, profile[k]), b = TransformT(apex, profile[k + 1]);
    if ((a.x() - x_side) * (b.x() - x_side) > 0 || a.x() == b.x()) continue;
    // Between the two images, find the crossing on the true segment (alpha is monotonic along a
    // straight segment), by bisection on its parameter.
    double lo = 0, hi = 1;
    const double sa = a.x() - x_side;
    for (int it = 0; it < 60; ++it) {
      const double m = 0.5 * (lo + hi);
      const Point2 pm = (1 - m) * profile[k] + m * profile[k + 1];
      const double sm = TransformT(apex, pm).x() - x_side;
      ((sm > 0) == (sa > 0) ? lo : hi) = m;
    }
    const Point2 p = (1 - lo) * profile[k] + lo * profile[k + 1];
    hits.push_back({(p - apex).norm(), p});
  }
  std::sort(
      hits.begin(), hits.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<Point2> out;
  for (const auto& h : hits) out.push_back(h.second);
  return out;
}

}  // namespace povscan::planner
