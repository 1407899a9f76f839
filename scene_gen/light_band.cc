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

namespace {

// Rays from O in the probe frame, direction (a, b, 1): a across the fan, b across the sheet. Each
// hit inside the lit sheet is projected into the camera; the rows they reach are kept.
class LightSampler {
 public:
  LightSampler(
      const Probe& probe, int cam, const RigidTransform& X_WP, const RayCaster& truth, double w)
      : c_(probe.cameras.at(cam)),
        X_WP_(X_WP),
        X_PW_(X_WP.inverse()),
        X_CW_((X_WP * c_.X_PC).inverse()),
        truth_(truth),
        w_(w),
        tan_fan_(std::tan(probe.laser.fan_half_angle_deg * M_PI / 180)) {}

  // The depth (z_P) the ray meets a surface at, NaN if none; records it if lit.
  double Cast(double a, double b) {
    const auto hit =
        truth_.Cast(X_WP_.translation(), Vector3d(X_WP_.linear() * Vector3d(a, b, 1).normalized()));
    if (!hit) return std::nan("");
    const Vector3d p_P = X_PW_ * hit->p_W;
    if (std::abs(p_P.y()) <= w_ && p_P.z() > 0 && std::abs(p_P.x()) <= p_P.z() * tan_fan_ + 1e-9) {
      const Vector3d p_C = X_CW_ * hit->p_W;
      if (p_C.z() > 0) {
        // With lens distortion the point lands where cv::projectPoints puts it (the render's
        // mesh camera agrees with it, docs/lens_distortion.md).
        const double v =
            c_.distortion.Any() ? c_.ProjectCamera(p_C).y() : c_.fy * p_C.y() / p_C.z() + c_.cy;
        v_min_ = std::min(v_min_, v);
        v_max_ = std::max(v_max_, v);
      }
    }
    return p_P.z();
  }

  // Where the meeting depth jumps between two rays (an edge, a silhouette, a shadow's start),
  // rays in between find the surface close to both sides of it.
  void Refine(double a0, double b0, double d0, double a1, double b1, double d1, int levels) {
    const bool miss0 = std::isnan(d0), miss1 = std::isnan(d1);
    if (levels == 0 || (miss0 && miss1)) return;
    if (!miss0 && !miss1 && std::abs(d0 - d1) <= kJumpMm) return;
    const double am = 0.5 * (a0 + a1), bm = 0.5 * (b0 + b1);
    const double dm = Cast(am, bm);
    Refine(a0, b0, d0, am, bm, dm, levels - 1);
    Refine(am, bm, dm, a1, b1, d1, levels - 1);
  }

  double tan_fan() const { return tan_fan_; }
  bool Empty() const { return v_min_ > v_max_; }
  double v_min() const { return v_min_; }
  double v_max() const { return v_max_; }

  static constexpr double kJumpMm = 0.5;

 private:
  const CameraModel& c_;
  const RigidTransform X_WP_, X_PW_, X_CW_;
  const RayCaster& truth_;
  const double w_, tan_fan_;
  double v_min_{1e300}, v_max_{-1e300};
};

}  // namespace

std::optional<std::array<int, 2>> LitRowBand(const Probe& probe,
                                             int cam,
                                             const RigidTransform& X_WP,
                                             const RayCaster& truth,
                                             double albedo,
                                             const LightBandParams& params) {
  const CameraModel& c = probe.cameras.at(cam);
  const double w = LitHalfThicknessMm(probe, albedo);
  if (w <= 0) return std::nullopt;
  LightSampler s(probe, cam, X_WP, truth, w);
  const int n_fan = std::max(2, params.rays_per_column * c.width);
  const int n_thick = std::max(3, params.thickness_rays | 1);
  constexpr int kLevels = 10;  // refinement to 1/1024 of a ray spacing
  std::vector<double> prev_b(n_thick), prev_d(n_thick), b(n_thick), d(n_thick);
  double prev_a = 0;
  for (int i = 0; i < n_fan; ++i) {
    const double a = s.tan_fan() * (2.0 * i / (n_fan - 1) - 1);
    // Across the sheet: rays reaching y_P = t w at the depth the plane's own ray meets (or the near
    // range if it meets nothing).
    const double d_plane = s.Cast(a, 0);
    const double depth = std::isnan(d_plane) ? probe.near_mm : std::max(1.0, d_plane);
    for (int k = 0; k < n_thick; ++k) {
      const double t = 0.99 * (2.0 * k / (n_thick - 1) - 1);
      b[k] = t * w / depth;
      d[k] = k == n_thick / 2 ? d_plane : s.Cast(a, b[k]);
      // A ray meeting the surface nearer or further than aimed at reaches another y_P: cast it
      // again aimed at the depth it met (|y_P| stays below 0.99 * 1.005 w).
      double aimed = depth;
      for (int again = 0;
           again < 3 && t != 0 && !std::isnan(d[k]) && std::abs(d[k] - aimed) > 0.005 * aimed;
           ++again) {
        aimed = std::max(1.0, d[k]);
        b[k] = t * w / aimed;
        d[k] = s.Cast(a, b[k]);
      }
      if (k > 0) s.Refine(a, b[k - 1], d[k - 1], a, b[k], d[k], kLevels);
      if (i > 0) s.Refine(prev_a, prev_b[k], prev_d[k], a, b[k], d[k], kLevels);
    }
    prev_a = a;
    prev_b = b;
    prev_d = d;
  }
  if (s.Empty()) return std::nullopt;
  const int first = static_cast<int>(std::floor(s.v_min() + 0.5 - params.margin_rows));
  const int last = static_cast<int>(std::ceil(s.v_max() - 0.5 + params.margin_rows));
  if (last < 0 || first > c.height - 1) return std::nullopt;
  return std::array<int, 2>{std::max(0, first), std::min(c.height - 1, last)};
}

}  // namespace povscan::scene_gen
