#include "core/probe.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/scene.h"

namespace povscan {

using Eigen::Vector2d;
using Eigen::Vector3d;

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

Vector2d LensDistortion::Distort(const Vector2d& q) const {
  const double x = q.x(), y = q.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Matrix2d LensDistortion::Jacobian(const Vector2d& q) const {
  const double x = q.x(), y = q.y(), r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double dradial_dr2 = k1 + r2 * (2 * k2 + 3 * r2 * k3);  // d radial / d r^2
  Eigen::Matrix2d J;
  J(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1 * y + 6 * p2 * x;
  J(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  J(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1 * x + 2 * p2 * y;
  J(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1 * y + 2 * p2 * x;
  return J;
}

bool LensDistortion::Undistort(const Vector2d& xy_d, Vector2d* xy) const {
  Vector2d q = xy_d;
  if (!Any()) {
    *xy = q;
    return true;
  }
  // Newton's method on F(q) = Distort(q) - xy_d, halving a step that does not reduce |F|.
  Vector2d F = Distort(q) - xy_d;
  for (int it = 0; it < 100; ++it) {
    if (F.norm() <= 1e-15 * (1 + xy_d.norm())) break;
    const Eigen::Matrix2d J = Jacobian(q);
    if (!(std::abs(J.determinant()) > 1e-12)) return false;
    Vector2d step = J.partialPivLu().solve(F);
    double scale = 1;
    Vector2d next = q - step, F_next = Distort(next) - xy_d;
    while (F_next.norm() >= F.norm() && scale > 1e-6) {
      scale *= 0.5;
      next = q - scale * step;
      F_next = Distort(next) - xy_d;
    }
    if (F_next.norm() >= F.norm()) break;  // no further progress: at machine precision
    q = next;
    F = F_next;
  }
  if (!(F.norm() <= 1e-12 * (1 + xy_d.norm()))) return false;
  *xy = q;
  return true;
}

Vector2d CameraModel::ProjectCamera(const Vector3d& p) const {
  const Vector2d d = distortion.Distort(Vector2d(p.x() / p.z(), p.y() / p.z()));
  return {cx + fx * d.x(), cy + fy * d.y()};
}

Vector2d CameraModel::Project(const Vector3d& p_PQ) const {
  return ProjectCamera(X_PC.inverse() * p_PQ);
}

Vector3d CameraModel::RayCamera(double u, double v) const {
  const Vector2d d((u - cx) / fx, (v - cy) / fy);
  if (!distortion.Any()) return Vector3d(d.x(), d.y(), 1.0).normalized();
  Vector2d q;
  if (!distortion.Undistort(d, &q)) return Vector3d::Constant(std::nan(""));
  return Vector3d(q.x(), q.y(), 1.0).normalized();
}

double SensorTiming::MaxFrameRate(int rows) const {
  const double t_ms = fixed_ms + rows * per_row_us * 1e-3;
  return std::min(max_fps, 1000.0 / t_ms);
}

bool Probe::PixelToLaserPlane(int cam, double u, double v, Vector3d* p_PQ) const {
  const CameraModel& c = cameras.at(cam);
  const Vector3d origin = c.X_PC.translation();
  const Vector3d dir = c.X_PC.linear() * c.RayCamera(u, v);
  const Vector3d& n = laser_plane_P.normal();
  const double along = n.dot(dir);
  if (!(std::abs(along) >= 1e-12)) return false;  // parallel, or no ray (NaN)
  const double t = -laser_plane_P.signedDistance(origin) / along;
  if (t <= 0) return false;
  *p_PQ = origin + t * dir;
  return true;
}

std::array<int, 2> Probe::RowWindow(int cam, double z0, double z1, double margin_px) const {
  const CameraModel& c = cameras.at(cam);
  double vmin = 1e300, vmax = -1e300;
  const double tan_fan = std::tan(DegToRad(laser.fan_half_angle_deg));
  constexpr int kSteps = 32;
  for (int i = 0; i <= kSteps; ++i) {
    const double z = z0 + (z1 - z0) * i / kSteps;
    for (int j = -kSteps; j <= kSteps; ++j) {
      const Vector3d p(z * tan_fan * j / kSteps, 0, z);
      const Vector3d p_C = c.X_PC.inverse() * p;
      if (p_C.z() <= 0) continue;
      const Vector2d uv = c.ProjectCamera(p_C);
      if (uv.x() < -0.5 || uv.x() > c.width - 0.5) continue;
      vmin = std::min(vmin, uv.y());
      vmax = std::max(vmax, uv.y());
    }
  }
  if (vmin > vmax) return {0, c.height - 1};
  const int first = std::clamp(static_cast<int>(std::floor(vmin - margin_px)), 0, c.height - 1);
  const int last = std::clamp(static_cast<int>(std::ceil(vmax + margin_px)), 0, c.height - 1);
  return {first, last};
}

FieldOfView ComputeFieldOfView(const Probe& probe, int cam) {
  const CameraModel& c = probe.cameras.at(cam);
  const double u0 = -0.5, u1 = c.width - 0.5, v0 = -0.5, v1 = c.height - 0.5;
  Vector3d p00, p10, p01, p11;  // (u, v) corners on the laser plane
  const bool ok =
      probe.PixelToLaserPlane(cam, u0, v0, &p00) && probe.PixelToLaserPlane(cam, u1, v0, &p10) &&
      probe.PixelToLaserPlane(cam, u0, v1, &p01) && probe.PixelToLaserPlane(cam, u1, v1, &p11);
  POVSCAN_THROW_UNLESS(ok, c.name, "a sensor corner does not see the laser plane");
  FieldOfView f;
  const double z_top = 0.5 * (p00.z() + p10.z()), z_bottom = 0.5 * (p01.z() + p11.z());
  const bool top_is_near = z_top < z_bottom;
  f.near_mm = std::min(z_top, z_bottom);
  f.far_mm = std::max(z_top, z_bottom);
  f.width_near_mm = top_is_near ? std::abs(p10.x() - p00.x()) : std::abs(p11.x() - p01.x());
  f.width_far_mm = top_is_near ? std::abs(p11.x() - p01.x()) : std::abs(p10.x() - p00.x());
  // Apex: intersection of the side lines (p00,p01) and (p10,p11) in the x-z plane.
  const Vector2d a(p00.x(), p00.z()), b(p01.x(), p01.z()), c2(p10.x(), p10.z()),
      d(p11.x(), p11.z());
  const Vector2d r = b - a, s = d - c2;
  const double den = r.x() * s.y() - r.y() * s.x();
  POVSCAN_THROW_UNLESS(std::abs(den) > 1e-12, c.name, "the trapezoid's sides are parallel");
  const double t = ((c2 - a).x() * s.y() - (c2 - a).y() * s.x()) / den;
  const Vector2d apex = a + t * r;
  f.apex_P = Vector3d(apex.x(), 0, apex.y());
  // Depth resolution along the centre column.
  auto depth_at = [&](double v) {
    Vector3d p;
    probe.PixelToLaserPlane(cam, c.cx, v, &p);
    return p.z();
  };
  constexpr double h = 1e-3;
  const double r_top = std::abs(depth_at(v0 + h) - depth_at(v0)) / h;
  const double r_bottom = std::abs(depth_at(v1) - depth_at(v1 - h)) / h;
  f.mm_per_px_near = top_is_near ? r_top : r_bottom;
  f.mm_per_px_far = top_is_near ? r_bottom : r_top;
  return f;
}

double LineWidthAt(const Probe& probe, double depth) {
  const FieldOfView f = ComputeFieldOfView(probe, 0);
  return f.width_near_mm +
         (f.width_far_mm - f.width_near_mm) * (depth - f.near_mm) / (f.far_mm - f.near_mm);
}

Probe DesignProbe(const ProbeDesign& d, const LaserModel& laser, const SensorTiming& timing) {
  // Half-width grows linearly with depth: w(z) = k (z - z_apex). The apex O' is where the
  // camera's image-vertical axis pierces the laser plane (see docs/probe_design.md).
  POVSCAN_THROW_UNLESS(d.far_mm > d.near_mm && d.near_mm > 0,
                       "probe.design",
                       "need 0 < near_mm < far_mm; got near ",
                       d.near_mm,
                       " far ",
                       d.far_mm);
  POVSCAN_THROW_UNLESS(d.width_far_mm > d.width_near_mm && d.width_near_mm > 0,
                       "probe.design",
                       "need 0 < width_near_mm < width_far_mm; got ",
                       d.width_near_mm,
                       " and ",
                       d.width_far_mm);
  const double k = (d.width_far_mm - d.width_near_mm) / (2 * (d.far_mm - d.near_mm));
  const double z_apex = d.near_mm - 0.5 * d.width_near_mm / k;
  const double s_n = d.near_mm - z_apex, s_f = d.far_mm - z_apex;
  const double W = d.line_samples, H = d.depth_pixels;
  const double sin_t = 2 * k * H * (1 / (1 - s_n / s_f) - 0.5) / W;
  POVSCAN_THROW_UNLESS(sin_t > 0 && sin_t < 1,
                       "probe.design",
                       "no triangulation angle fits these figures (sin = ",
                       sin_t,
                       "); change depth_pixels or line_samples");
  const double cos_t = std::sqrt(1 - sin_t * sin_t);
  const double f = 0.5 * W * cos_t / k;
  const double L = H * cos_t / (f * (1 / s_n - 1 / s_f));
  Probe p;
  p.near_mm = d.near_mm;
  p.far_mm = d.far_mm;
  p.laser = laser;
  p.timing = timing;
  for (int side = 0; side < 2; ++side) {
    const double sgn = side == 0 ? 1 : -1;
    CameraModel c;
    c.name = side == 0 ? "cam0" : "cam1";
    c.width = d.line_samples;
    c.height = d.depth_pixels;
    c.fx = c.fy = f;
    c.cx = 0.5 * (W - 1);
    c.cy = 0.5 * (H - 1);
    Eigen::Matrix3d R;
    R.col(0) = Vector3d(sgn, 0, 0);
    R.col(1) = Vector3d(0, sgn * cos_t, sin_t);
    R.col(2) = Vector3d(0, -sgn * sin_t, cos_t);
    c.X_PC = RigidTransform::Identity();
    c.X_PC.linear() = R;
    c.X_PC.translation() = Vector3d(0, sgn * L * cos_t, z_apex + L * sin_t);
    p.cameras.push_back(c);
  }
  return p;
}

void CheckDistortion(const CameraModel& c, const std::string& source) {
  if (!c.distortion.Any()) return;
  // The map must stay one-to-one over the sensor: every pixel undistorts, and along each ray from
  // the principal point to the sensor's border the Jacobian keeps a positive determinant.
  constexpr int kSteps = 24;
  for (int i = 0; i <= kSteps; ++i)
    for (int j = 0; j <= kSteps; ++j) {
      if (i != 0 && i != kSteps && j != 0 && j != kSteps) continue;  // the border
      const double u = -0.5 + c.width * static_cast<double>(i) / kSteps;
      const double v = -0.5 + c.height * static_cast<double>(j) / kSteps;
      Vector2d q;
      const bool ok = c.distortion.Undistort(Vector2d((u - c.cx) / c.fx, (v - c.cy) / c.fy), &q);
      POVSCAN_THROW_UNLESS(ok,
                           source,
                           "the distortion of camera ",
                           c.name,
                           " folds over inside its sensor (pixel ",
                           u,
                           ", ",
                           v,
                           " has no ray); use smaller coefficients");
      for (int s = 0; s <= 64; ++s) {
        const double det = c.distortion.Jacobian(q * (s / 64.0)).determinant();
        POVSCAN_THROW_UNLESS(det > 0.05,
                             source,
                             "the distortion of camera ",
                             c.name,
                             " folds over inside its sensor (towards pixel ",
                             u,
                             ", ",
                             v,
                             "); use smaller coefficients");
      }
    }
}

namespace {

// A 64-bit FNV-1a hash, hex.
std::string Fnv1a(const std::string& text) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ULL;
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

LensDistortion ReadDistortion(const YamlNode& node) {
  YamlMap m(node);
  LensDistortion d;
  m.Get("k1", &d.k1, Between(-5, 5));
  m.Get("k2", &d.k2, Between(-50, 50));
  m.Get("p1", &d.p1, Between(-0.1, 0.1));
  m.Get("p2", &d.p2, Between(-0.1, 0.1));
  m.Get("k3", &d.k3, Between(-500, 500));
  m.Finish();
  return d;
}

}  // namespace

std::string ProbeIdentity(const Probe& p) {
  if (!p.id.empty()) return p.id;
  std::ostringstream os;
  os.precision(17);
  os << p.near_mm << ' ' << p.far_mm << ' ' << p.laser.fan_half_angle_deg << ' '
     << p.laser.stripe_sigma_mm;
  for (const CameraModel& c : p.cameras) {
    os << ' ' << c.width << ' ' << c.height << ' ' << c.fx << ' ' << c.fy << ' ' << c.cx << ' '
       << c.cy;
    for (double k : c.distortion.Coefficients()) os << ' ' << k;
    os << ' ' << c.X_PC.matrix().format(Eigen::IOFormat(17));
  }
  os << ' ' << p.X_FP.matrix().format(Eigen::IOFormat(17));
  return "sim-" + Fnv1a(os.str());
}

Probe LoadProbe(const YamlNode& node) {
  YamlMap m(node);
  std::string id;
  m.Get("id", &id);
  ProbeDesign design;
  if (auto n = m.Maybe("design")) {
    YamlMap dm(*n);
    dm.Get("near_mm", &design.near_mm, Positive());
    dm.Get("far_mm", &design.far_mm, Positive());
    dm.Get("width_near_mm", &design.width_near_mm, Positive());
    dm.Get("width_far_mm", &design.width_far_mm, Positive());
    dm.Get("line_samples", &design.line_samples, Between(16, 8192));
    dm.Get("depth_pixels", &design.depth_pixels, Between(16, 8192));
    dm.Finish();
    POVSCAN_THROW_UNLESS(design.far_mm > design.near_mm,
                         n->Source(),
                         "far_mm (",
                         design.far_mm,
                         ") must exceed near_mm (",
                         design.near_mm,
                         ")");
    POVSCAN_THROW_UNLESS(design.width_far_mm > design.width_near_mm,
                         n->Source(),
                         "width_far_mm (",
                         design.width_far_mm,
                         ") must exceed width_near_mm (",
                         design.width_near_mm,
                         ")");
  }
  LaserModel laser;
  if (auto n = m.Maybe("laser")) {
    YamlMap lm(*n);
    lm.Get("fan_half_angle_deg", &laser.fan_half_angle_deg, {0, 80, false, true});
    lm.Get("stripe_sigma_mm", &laser.stripe_sigma_mm, Positive());
    lm.Get("peak_irradiance", &laser.peak_irradiance, Positive());
    lm.Get("reference_distance_mm", &laser.reference_distance_mm, Positive());
    lm.Finish();
  }
  SensorTiming timing;
  if (auto n = m.Maybe("timing")) {
    YamlMap tm(*n);
    tm.Get("fixed_ms", &timing.fixed_ms, NonNegative());
    tm.Get("per_row_us", &timing.per_row_us, NonNegative());
    tm.Get("max_fps", &timing.max_fps, Positive());
    tm.Finish();
  }
  RigidTransform X_FP = RigidTransform::Identity();
  if (auto n = m.Maybe("tool")) X_FP = ReadPose(*n);
  std::vector<std::pair<LensDistortion, std::string>> lenses;  // per camera, with its source
  if (auto n = m.Maybe("distortion")) {
    if (n->IsSequence()) {
      const auto els = n->Elements();
      POVSCAN_THROW_UNLESS(els.size() == 2,
                           n->Source(),
                           "a distortion list needs one map per camera (2), got ",
                           els.size());
      for (const auto& e : els) lenses.emplace_back(ReadDistortion(e), e.Source());
    } else {
      const LensDistortion d = ReadDistortion(*n);
      lenses = {{d, n->Source()}, {d, n->Source()}};
    }
  }
  m.Finish();
  Probe p;
  try {
    p = DesignProbe(design, laser, timing);
  } catch (const Error& e) {
    throw Error(node.Source(), e.message());
  }
  p.X_FP = X_FP;
  p.id = id;
  for (size_t k = 0; k < lenses.size(); ++k) {
    p.cameras[k].distortion = lenses[k].first;
    CheckDistortion(p.cameras[k], lenses[k].second);
  }
  return p;
}

}  // namespace povscan
