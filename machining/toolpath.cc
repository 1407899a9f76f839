#include "machining/toolpath.h"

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
