#include "core/pose.h"

#include <cmath>
#include <iomanip>
#include <sstream>

namespace povscan {

Eigen::Matrix3d RotationFromZyz(double yaw_deg, double pitch_deg, double roll_deg) {
  using Eigen::AngleAxisd;
  using Eigen::Vector3d;
  return (AngleAxisd(DegToRad(yaw_deg), Vector3d::UnitZ()) *
          AngleAxisd(DegToRad(pitch_deg), Vector3d::UnitY()) *
          AngleAxisd(DegToRad(roll_deg), Vector3d::UnitZ()))
      .toRotationMatrix();
}

RigidTransform ToTransform(const VPlusLocation& l) {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = RotationFromZyz(l.yaw, l.pitch, l.roll);
  X.translation() = Eigen::Vector3d(l.x, l.y, l.z);
  return X;
}

VPlusLocation ToVPlus(const RigidTransform& X) {
  const Eigen::Matrix3d& R = X.linear();
  VPlusLocation l;
  l.x = X.translation().x();
  l.y = X.translation().y();
  l.z = X.translation().z();
  // R = Rz(a) Ry(b) Rz(c): R(2,2) = cos b, R(0,2) = cos a sin b, R(1,2) = sin a sin b,
  // R(2,0) = -sin b cos c, R(2,1) = sin b sin c.
  const double sin_b = std::hypot(R(0, 2), R(1, 2));
  const double b = std::atan2(sin_b, R(2, 2));
  constexpr double kGimbalEps = 1e-12;
  if (sin_b > kGimbalEps) {
    l.yaw = RadToDeg(std::atan2(R(1, 2), R(0, 2)));
    l.pitch = RadToDeg(b);
    l.roll = RadToDeg(std::atan2(R(2, 1), -R(2, 0)));
  } else if (R(2, 2) > 0) {
    // b = 0: R = Rz(a + c).
    l.yaw = RadToDeg(std::atan2(R(1, 0), R(0, 0)));
    l.pitch = 0;
    l.roll = 0;
  } else {
    // b = 180: R = Rz(a) diag(-1, 1, -1) Rz(c); R(1,0) = sin(c - a), R(1,1) = cos(a - c).
    l.yaw = RadToDeg(std::atan2(-R(1, 0), R(1, 1)));
    l.pitch = 180;
    l.roll = 0;
  }
  auto wrap = [](double deg) { return deg <= -180 ? deg + 360 : deg; };
  l.yaw = wrap(l.yaw);
  l.roll = wrap(l.roll);
  return l;
}

std::string FormatVPlus(const VPlusLocation& l, int precision) {
  std::ostringstream os;
  // + 0.0 turns a negative zero into zero, so that "-0.0000" never appears.
  os << std::fixed << std::setprecision(precision) << l.x + 0.0 << ' ' << l.y + 0.0 << ' '
     << l.z + 0.0 << ' ' << l.yaw + 0.0 << ' ' << l.pitch + 0.0 << ' ' << l.roll + 0.0;
  return os.str();
}

}  // namespace povscan
