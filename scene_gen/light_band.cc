#include "scene_gen/light_band.h"

#include <algorithm>
#include <cmath>

#include "scene_gen/pov_writer.h"

namespace povscan::scene_gen {
using Eigen::Vector3d;

double LitHalfThicknessMm(const Probe& probe, double albedo) {
  // albedo * power * exp(-y^2 / 2 sigma^2) >= 0.5 / 65535, the brightest the sheet can be.
  const double peak = albedo * LaserSourcePower(probe) * 2 * 65535;
  if (peak <= 1) return 0;
  return probe.laser.stripe_sigma_mm * std::sqrt(2 * std::log(peak));
}

std::optional<std::array<int, 2>> LitRowBand(const Probe& probe,
                                             int cam,
                                             const RigidTransform& X_WP,
                                             const RayCaster& truth,
                                             double albedo,
                                             const LightBandParams& params) {
  const CameraModel& c = probe.cameras.at(cam);
  const double w = LitHalfThicknessMm(probe, albedo);
  if (w <= 0) return std::nullopt;
  const RigidTransform X_CW = (X_WP * c.X_PC).inverse();
  const Vector3d p_WO = X_WP.translation();
  const double tan_fan = std::tan(probe.laser.fan_half_angle_deg * M_PI / 180);
  const int n_fan = std::max(2, params.rays_per_column * c.width);
  const int n_thick = std::max(1, params.thickness_rays | 1);
  double v_min = 1e300, v_max = -1e300;
  auto add = [&](const Vector3d& d_P) {
    const auto hit = truth.Cast(p_WO, Vector3d(X_WP.linear() * d_P.normalized()));
    if (!hit) return false;
    const Vector3d p_P = X_WP.inverse() * hit->p_W;
    if (std::abs(p_P.y()) > w || p_P.z() <= 0 || std::abs(p_P.x()) > p_P.z() * tan_fan + 1e-9)
      return true;  // met a surface, but outside the lit sheet
    const Vector3d p_C = X_CW * hit->p_W;
    if (p_C.z() <= 0) return true;
    const double v = c.fy * p_C.y() / p_C.z() + c.cy;
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    return true;
  };
  for (int i = 0; i < n_fan; ++i) {
    const double a = tan_fan * (2.0 * i / (n_fan - 1) - 1);
    // The sheet's lit thickness subtends w / depth at O: spread the rays over it at the depth the
    // plane's own ray meets, or at the near range if it meets nothing.
    const auto centre = truth.Cast(p_WO, Vector3d(X_WP.linear() * Vector3d(a, 0, 1).normalized()));
    double depth = probe.near_mm;
    if (centre) depth = std::max(1.0, (X_WP.inverse() * centre->p_W).z());
    const double b_max = w / depth;
    for (int k = 0; k < n_thick; ++k)
      add(Vector3d(a, n_thick == 1 ? 0 : b_max * (2.0 * k / (n_thick - 1) - 1), 1));
  }
  if (v_min > v_max) return std::nullopt;
  const int first = static_cast<int>(std::floor(v_min + 0.5 - params.margin_rows));
  const int last = static_cast<int>(std::ceil(v_max - 0.5 + params.margin_rows));
  if (last < 0 || first > c.height - 1) return std::nullopt;
  return std::array<int, 2>{std::max(0, first), std::min(c.height - 1, last)};
}

}  // namespace povscan::scene_gen
