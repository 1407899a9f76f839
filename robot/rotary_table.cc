#include "robot/rotary_table.h"

#include <Eigen/Geometry>
#include <cmath>

namespace povscan::robot {

RigidTransform RotaryTable::X_WT(double deg) const {
  const Eigen::Vector3d c(center.x(), center.y(), 0);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = c - X.linear() * c;
  return X;
}

CylinderSolid RotaryTable::Disc() const {
  return {Eigen::Vector3d(center.x(), center.y(), top_z_mm - thickness_mm),
          Eigen::Vector3d(center.x(), center.y(), top_z_mm),
          radius_mm};
}

RotaryTable LoadRotaryTable(const YamlNode& node) {
  RotaryTable t;
  YamlMap m(node);
  m.Get("center", &t.center);
  const NumberRange world{-kWorldLimitMm, kWorldLimitMm};
  m.Get("top", &t.top_z_mm, world);
  m.Get("radius", &t.radius_mm, {0, kWorldLimitMm, false, true});
  m.Get("thickness", &t.thickness_mm, {0, kWorldLimitMm, false, true});
  m.Get("speed", &t.speed_deg_s, Positive());
  m.Get("acceleration", &t.acceleration_deg_s2, NonNegative());
  m.Finish();
  if (auto c = node.Child("center"); c.Defined()) CheckInWorld(c, {t.center.x(), t.center.y(), 0});
  return t;
}

}  // namespace povscan::robot
