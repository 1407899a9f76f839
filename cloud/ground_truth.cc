#include "cloud/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace povscan::cloud {

using Eigen::Vector3d;

std::vector<double> PointErrors(const PointCloud& cloud,
                                const Probe& probe,
                                const std::vector<RigidTransform>& frame_poses,
                                const RayCaster& truth) {
  std::vector<double> errors(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    const CloudPoint& q = cloud[i];
    const CameraModel& cam = probe.cameras.at(q.camera);
    const RigidTransform X_WC = frame_poses.at(q.frame) * cam.X_PC;
    const Vector3d o = X_WC.translation();
    const Vector3d d = X_WC.linear() * cam.RayCamera(q.column, q.row);
    const auto hit = truth.Cast(o, d);
    if (!hit) {
      errors[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    // |p - p_true|, signed by which side of the surface along the ray. When p was triangulated
    // with the true pose it lies on this ray and this is the along-ray difference; with a latched
    // (wrong) pose it is the registration error.
    const double along = (q.p_W - o).dot(d) - hit->t;
    errors[i] = std::copysign((q.p_W - hit->p_W).norm(), along);
  }
  return errors;
}

std::vector<bool> AtDepthEdges(const PointCloud& cloud,
                               const Probe& probe,
                               const std::vector<RigidTransform>& frame_poses,
                               const RayCaster& truth,
                               double jump_mm) {
  std::vector<bool> edge(cloud.size(), false);  // false: off the edges
  for (size_t i = 0; i < cloud.size(); ++i) {
    const CloudPoint& q = cloud[i];
    const CameraModel& cam = probe.cameras.at(q.camera);
    const RigidTransform X_WC = frame_poses.at(q.frame) * cam.X_PC;
    const Vector3d o = X_WC.translation();
    auto depth = [&](double du, double dv) {
      const auto hit = truth.Cast(o, X_WC.linear() * cam.RayCamera(q.column + du, q.row + dv));
      return hit ? hit->t : std::numeric_limits<double>::infinity();
    };
    const double t0 = depth(0, 0);
    if (!std::isfinite(t0)) continue;  // no surface at all: an outlier (no_surface), not an edge
    for (int du = -1; du <= 1 && !edge[i]; ++du)
      for (int dv = -1; dv <= 1 && !edge[i]; ++dv)
        if (du || dv) edge[i] = !(std::abs(depth(du, dv) - t0) <= jump_mm);
  }
  return edge;
}

ErrorStats SummarizeErrors(const std::vector<double>& errors, double threshold) {
  ErrorStats s;
  s.outlier_threshold_mm = threshold;
  std::vector<double> abs;
  abs.reserve(errors.size());
  double sum_sq = 0, sum = 0;
  for (double e : errors) {
    ++s.points;
    if (std::isnan(e)) {
      ++s.no_surface;
      ++s.outliers;
      continue;
    }
    abs.push_back(std::abs(e));
    sum_sq += e * e;
    sum += e;
    if (std::abs(e) > threshold) ++s.outliers;
  }
  if (!abs.empty()) {
    s.rms_mm = std::sqrt(sum_sq / abs.size());
    s.mean_mm = sum / abs.size();
    std::sort(abs.begin(), abs.end());
    s.p95_mm = abs[std::min(abs.size() - 1, static_cast<size_t>(std::ceil(0.95 * abs.size())) - 1)];
    s.max_mm = abs.back();
  }
  return s;
}

const char* TruthFlagName(TruthFlag f) {
  switch (f) {
    case TruthFlag::kValid:
      return "valid";
    case TruthFlag::kOutOfRange:
      return "out_of_range";
    case TruthFlag::kCameraOccluded:
      return "camera_occluded";
    case TruthFlag::kLaserShadowed:
      return "laser_shadowed";
    case TruthFlag::kGrazing:
      return "grazing";
  }
  return "?";
}

namespace {

// The surface points of one image's laser plane that sensor column u can image, found by exact
// ray casting: along the straight line L_u for a pinhole, along the curve of pixels (u, v) for a
// distorted camera (the column's rays no longer form a plane).
class ColumnTracer {
 public:
  ColumnTracer(const Probe& probe, int cam, const RigidTransform& X_WP, const RayCaster& truth)
      : probe_(probe), cam_(cam), X_WP_(X_WP), truth_(truth) {}

  // Calls visit(hit) for every surface point along column u, nearest to O first.
  template <typename Visit>
  void Trace(int u, int first_row, int last_row, const Visit& visit) const {
    if (probe_.cameras[cam_].distortion.Any())
      TraceCurve(u, first_row, last_row, visit);
    else
      TraceLine(u, visit);
  }

 private:
  template <typename Visit>
  void TraceLine(int u, const Visit& visit) const {
    const CameraModel& cam = probe_.cameras[cam_];
    // L_u in the probe frame: two laser-plane points seen by column u.
    Vector3d a_P, b_P;
    if (!probe_.PixelToLaserPlane(cam_, u, cam.cy - 50, &a_P) ||
        !probe_.PixelToLaserPlane(cam_, u, cam.cy + 50, &b_P))
      return;
    Vector3d dir_P = (b_P - a_P).normalized();
    if (dir_P.z() < 0) dir_P = -dir_P;
    // Start just in front of O, run past the far range.
    const Vector3d start_P = a_P + dir_P * ((1.0 - a_P.z()) / dir_P.z());
    const double length = (probe_.far_mm + 50 - 1.0) / dir_P.z();
    CastAlong(X_WP_ * start_P, X_WP_.linear() * dir_P, 0, length, visit);
  }

  // The curve q(v) of laser-plane points seen by pixels (u, v) is followed in chords of kStep
  // rows; a hit on a chord is moved onto the curve by re-casting a chord of +-kRefine rows about
  // the row the hit projects to, until it stays put.
  template <typename Visit>
  void TraceCurve(int u, int first_row, int last_row, const Visit& visit) const {
    constexpr double kStep = 4.0, kRefine = 0.01;
    const double v0 = first_row - 1.0, v1 = last_row + 1.0;
    const int n = std::max(1, static_cast<int>(std::ceil((v1 - v0) / kStep)));
    for (int i = 0; i < n; ++i) {
      const double va = v0 + (v1 - v0) * i / n, vb = v0 + (v1 - v0) * (i + 1) / n;
      Vector3d a, b;
      if (!Point(u, va, &a) || !Point(u, vb, &b)) continue;
      const double len = (b - a).norm();
      if (len <= 0) continue;
      CastAlong(a, (b - a) / len, 0, len, [&](const RayHit& chord_hit) {
        RayHit hit = chord_hit;
        for (int it = 0; it < 4; ++it) {
          const Eigen::Vector2d uv = probe_.cameras[cam_].ProjectCamera(
              (X_WP_ * probe_.cameras[cam_].X_PC).inverse() * hit.p_W);
          Vector3d c, d;
          if (!Point(u, uv.y() - kRefine, &c) || !Point(u, uv.y() + kRefine, &d)) break;
          const Vector3d dir = (d - c).normalized();
          const auto h = truth_.Cast(c - dir * kRefine, dir, 0, (d - c).norm() + 2 * kRefine);
          if (!h) break;
          const double moved = (h->p_W - hit.p_W).norm();
          hit = *h;
          if (moved < 1e-10) break;
        }
        visit(hit);
      });
    }
  }

  // The laser-plane point of pixel (u, v), world frame.
  bool Point(double u, double v, Vector3d* p_W) const {
    Vector3d p_P;
    if (!probe_.PixelToLaserPlane(cam_, u, v, &p_P)) return false;
    *p_W = X_WP_ * p_P;
    return true;
  }

  template <typename Visit>
  void CastAlong(
      const Vector3d& o, const Vector3d& d, double t0, double t1, const Visit& visit) const {
    double t = t0;
    for (int guard = 0; guard < 64; ++guard) {
      const auto hit = truth_.Cast(o, d, t, t1);
      if (!hit) break;
      t = hit->t + 1e-7;
      visit(*hit);
    }
  }

  const Probe& probe_;
  int cam_;
  const RigidTransform& X_WP_;
  const RayCaster& truth_;
};

}  // namespace

std::vector<std::vector<TruthCrossing>> TrueStripe(const Probe& probe,
                                                   int cam_index,
                                                   const RigidTransform& X_WP,
                                                   const RayCaster& truth,
                                                   int first_row,
                                                   int last_row,
                                                   double grazing_deg) {
  const CameraModel& cam = probe.cameras.at(cam_index);
  const RigidTransform X_WC = X_WP * cam.X_PC;
  const RigidTransform X_PW = X_WP.inverse();
  const Vector3d C_W = X_WC.translation();
  const Vector3d O_W = X_WP.translation();
  const double tan_fan = std::tan(DegToRad(probe.laser.fan_half_angle_deg));
  const double cos_grazing = std::cos(DegToRad(grazing_deg));
  last_row = last_row < 0 ? cam.height - 1 : last_row;
  constexpr double kFaceOffset = 1e-3;  // mm: probe points either side of a face
  const ColumnTracer tracer(probe, cam_index, X_WP, truth);
  std::vector<std::vector<TruthCrossing>> out(cam.width);
  for (int u = 0; u < cam.width; ++u) {
    tracer.Trace(u, first_row, last_row, [&](const RayHit& hit) {
      const Vector3d& p = hit.p_W;
      // A face shared inside the union has solid on both sides.
      const bool boundary =
          truth.Inside(p + kFaceOffset * hit.n_W) != truth.Inside(p - kFaceOffset * hit.n_W);
      if (!boundary) return;
      const Vector3d p_C = X_WC.inverse() * p;
      if (p_C.z() <= 0) return;
      const Eigen::Vector2d uv = cam.ProjectCamera(p_C);
      if (uv.y() < first_row - 0.5 || uv.y() > last_row + 0.5) return;
      // A distorted column's chords meet at shared rows: a hit there is seen twice.
      for (const auto& prev : out[u])
        if ((prev.p_W - p).norm() < 1e-6) return;
      TruthCrossing c;
      c.v = uv.y();
      c.p_W = p;
      c.n_W = hit.n_W;
      const Vector3d p_P = X_PW * p;
      const Vector3d to_laser = (O_W - p).normalized();
      const double cos_inc = to_laser.dot(hit.n_W) * (hit.n_W.dot(C_W - p) > 0 ? 1 : -1);
      c.irradiance = std::max(0.0, cos_inc) * probe.laser.reference_distance_mm / (O_W - p).norm();
      if (p_P.z() < probe.near_mm || p_P.z() > probe.far_mm ||
          std::abs(p_P.x()) > p_P.z() * tan_fan)
        c.flag = TruthFlag::kOutOfRange;
      else if (!truth.SegmentClear(C_W, p, 1e-4))
        c.flag = TruthFlag::kCameraOccluded;
      else if (!truth.SegmentClear(O_W, p, 1e-4) || cos_inc <= 0)
        c.flag = TruthFlag::kLaserShadowed;
      else if (cos_inc < cos_grazing)
        c.flag = TruthFlag::kGrazing;
      out[u].push_back(c);
    });
  }
  return out;
}

void StripeComparison::Add(const StripeComparison& o) {
  truth_valid += o.truth_valid;
  truth_unmeasurable += o.truth_unmeasurable;
  detected += o.detected;
  matched += o.matched;
  false_detections += o.false_detections;
  wrong += o.wrong;
  missed += o.missed;
  ghost_columns += o.ghost_columns;
  ghost_detections += o.ghost_detections;
  for (int i = 0; i < 5; ++i) by_flag[i] += o.by_flag[i];
  sum_err_px += o.sum_err_px;
  sum_sq_err_px += o.sum_sq_err_px;
}

double StripeComparison::RmsPx() const { return matched ? std::sqrt(sum_sq_err_px / matched) : 0; }
double StripeComparison::BiasPx() const { return matched ? sum_err_px / matched : 0; }

namespace {

// True if row v lies within match_px of a ghost expected in this column.
bool NearGhost(const std::vector<GhostCrossing>* ghosts, double v, double match_px) {
  if (!ghosts) return false;
  for (const GhostCrossing& g : *ghosts)
    if (std::abs(v - g.v) <= match_px) return true;
  return false;
}

}  // namespace

StripeComparison CompareStripe(const image_proc::StripeProfile& profile,
                               const std::vector<std::vector<TruthCrossing>>& truth,
                               double match_px,
                               const std::vector<std::vector<GhostCrossing>>* ghosts) {
  StripeComparison c;
  for (size_t u = 0; u < profile.size() && u < truth.size(); ++u) {
    const auto& crossings = truth[u];
    const std::vector<GhostCrossing>* ghost =
        ghosts && u < ghosts->size() && !(*ghosts)[u].empty() ? &(*ghosts)[u] : nullptr;
    if (ghost) ++c.ghost_columns;
    bool any_valid = false, any = !crossings.empty();
    for (const auto& t : crossings) {
      any_valid = any_valid || t.flag == TruthFlag::kValid;
      ++c.by_flag[static_cast<int>(t.flag)];
    }
    if (any_valid)
      ++c.truth_valid;
    else if (any)
      ++c.truth_unmeasurable;
    const auto& s = profile[u];
    if (!s.valid) {
      if (any_valid) ++c.missed;
      continue;
    }
    ++c.detected;
    if (!any_valid) {
      ++c.false_detections;
      if (NearGhost(ghost, s.v, match_px)) ++c.ghost_detections;
      continue;
    }
    double best = std::numeric_limits<double>::infinity(), err = 0;
    for (const auto& t : crossings) {
      if (t.flag != TruthFlag::kValid) continue;
      if (std::abs(s.v - t.v) < best) {
        best = std::abs(s.v - t.v);
        err = s.v - t.v;
      }
    }
    if (best > match_px) {
      ++c.wrong;
      if (NearGhost(ghost, s.v, match_px)) ++c.ghost_detections;
      continue;
    }
    ++c.matched;
    c.sum_err_px += err;
    c.sum_sq_err_px += err * err;
  }
  return c;
}

}  // namespace povscan::cloud
