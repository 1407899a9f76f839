#include "machining/toolpath.h"

#include <algorithm>
#include <cmath>

namespace povscan::machining {

double RoundNgc(double v, bool up) {
  const double s = v / kNgcResolution;
  // A value already on the 0.0001 grid (within float noise) stays where it is.
  const double n = up ? std::ceil(s - 1e-6) : std::round(s);
  return n * kNgcResolution + 0.0;
}

namespace {
Eigen::Vector3d Rounded(const Eigen::Vector3d& p) {
  return {RoundNgc(p.x()), RoundNgc(p.y()), RoundNgc(p.z(), true)};
}
}  // namespace

void Toolpath::Rapid(const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = Rounded(p);
  if (!moves.empty() && moves.back().p == q) return;
  moves.push_back({true, q, 0});
}

void Toolpath::Feed(const Eigen::Vector3d& p, double feed) {
  const Eigen::Vector3d q = Rounded(p);
  if (!moves.empty() && moves.back().p == q) return;
  moves.push_back({false, q, feed});
}

void Toolpath::Retract() {
  if (moves.empty()) return;
  const Eigen::Vector3d p = moves.back().p;
  if (p.z() < safe_z) Rapid({p.x(), p.y(), safe_z});
}

void Toolpath::Enter(const Eigen::Vector3d& p, double approach_z, double plunge) {
  Retract();
  Rapid({p.x(), p.y(), safe_z});
  if (approach_z < safe_z && approach_z > p.z()) Rapid({p.x(), p.y(), approach_z});
  Feed(p, plunge);
}

std::vector<size_t> ThinAbove(const std::vector<double>& t,
                              const std::vector<double>& z,
                              double tol) {
  std::vector<size_t> keep{0};
  size_t a = 0;
  while (a + 1 < t.size()) {
    double lo = -1e300, hi = 1e300;
    size_t b = a + 1;
    for (size_t m = a + 1; m < t.size(); ++m) {
      const double dt = t[m] - t[a];
      if (dt <= 0) break;
      const double s = (z[m] - z[a]) / dt;
      if (s < lo || s > hi) break;  // the straight move to m would pass outside some band
      b = m;
      lo = std::max(lo, s);
      hi = std::min(hi, (z[m] + tol - z[a]) / dt);
    }
    keep.push_back(b);
    a = b;
  }
  return keep;
}

void Toolpath::FeedAlong(const std::vector<Eigen::Vector2d>& p,
                         const std::vector<double>& z,
                         double feed) {
  // Thinning holds along a straight XY line only: each straight run is thinned on its own.
  size_t start = 0;
  while (start < p.size()) {
    size_t end = start + 1;
    if (end < p.size()) {
      const Eigen::Vector2d dir = (p[end] - p[start]).normalized();
      while (end + 1 < p.size()) {
        const Eigen::Vector2d next = p[end + 1] - p[end];
        const double len = next.norm();
        if (len < 1e-12 || std::abs(dir.x() * next.y() - dir.y() * next.x()) > 1e-9 * len ||
            dir.dot(next) <= 0)
          break;
        ++end;
      }
    } else {
      end = start;
    }
    std::vector<double> t, zs;
    for (size_t k = start; k <= end && k < p.size(); ++k) {
      t.push_back(k == start ? 0 : t.back() + (p[k] - p[k - 1]).norm());
      zs.push_back(z[k]);
    }
    for (size_t k : ThinAbove(t, zs, kNgcResolution))
      Feed({p[start + k].x(), p[start + k].y(), zs[k]}, feed);
    if (end + 1 >= p.size()) break;
    start = end;
  }
}

double Toolpath::RapidLength() const {
  double l = 0;
  for (size_t k = 1; k < moves.size(); ++k)
    if (moves[k].rapid) l += (moves[k].p - moves[k - 1].p).norm();
  return l;
}

double Toolpath::FeedLength() const {
  double l = 0;
  for (size_t k = 1; k < moves.size(); ++k)
    if (!moves[k].rapid) l += (moves[k].p - moves[k - 1].p).norm();
  return l;
}

}  // namespace povscan::machining
