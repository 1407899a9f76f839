#include "cloud/triangulation.h"

namespace povscan::cloud {

std::optional<Eigen::Vector3d> TriangulatePixel(const Probe& probe, int cam, double u, double v) {
  Eigen::Vector3d p_P;
  if (!probe.PixelToLaserPlane(cam, u, v, &p_P)) return std::nullopt;
  if (p_P.z() < probe.near_mm || p_P.z() > probe.far_mm) return std::nullopt;
  return p_P;
}

std::optional<CloudPoint> MakePoint(const Probe& probe,
                                    int cam,
                                    const RigidTransform& X_WP,
                                    uint32_t frame,
                                    int u,
                                    const image_proc::StripeSample& s) {
  const auto p_P = TriangulatePixel(probe, cam, static_cast<double>(u), s.v);
  if (!p_P) return std::nullopt;
  const Eigen::Vector3d c_W = X_WP * probe.cameras.at(cam).X_PC.translation();  // optical centre
  CloudPoint q;
  q.p_W = X_WP * *p_P;
  q.frame = frame;
  q.camera = static_cast<uint8_t>(cam);
  q.column = static_cast<uint16_t>(u);
  q.row = static_cast<float>(s.v);
  q.intensity = static_cast<float>(s.peak);
  q.view_W = (c_W - q.p_W).normalized().cast<float>();
  return q;
}

int AddProfile(const Probe& probe,
               int cam,
               const RigidTransform& X_WP,
               uint32_t frame,
               const image_proc::StripeProfile& profile,
               PointCloud* cloud) {
  int added = 0;
  for (size_t u = 0; u < profile.size(); ++u) {
    if (!profile[u].valid) continue;
    if (auto q = MakePoint(probe, cam, X_WP, frame, static_cast<int>(u), profile[u])) {
      cloud->push_back(*q);
      ++added;
    }
  }
  return added;
}

}  // namespace povscan::cloud
