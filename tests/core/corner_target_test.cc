#include "core/corner_target.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/pose.h"
#include "core/ray_caster.h"

namespace povscan {
namespace {

using Eigen::Vector3d;

Workpiece WorkpieceOf(const CornerTarget& t) {
  Workpiece w;
  w.parts = {t.Floor(), t.Wall()};
  return w;
}

// A ray down the line y = 0 from above finds the floor before the foot and the wall's face past
// it, where the face's height is (x - foot) tan(angle) and its normal is WallNormal().
TEST(CornerTargetTest, TheWallLeavesTheFloorAtItsAngle) {
  for (double angle : {45.0, 60.0, 75.0, 90.0}) {
    CornerTarget t;
    t.wall_angle_deg = angle;
    t.Check("test");
    const RayCaster caster(WorkpieceOf(t));
    const Vector3d down(0, 0, -1);
    const auto floor = caster.Cast(Vector3d(t.foot_x_mm - 5, 3, 200), down);
    ASSERT_TRUE(floor) << angle;
    EXPECT_NEAR(floor->p_W.z(), t.floor_top_mm, 1e-9);
    // Along a ray towards the face from the corner's side, level with mid-height.
    const double z = t.floor_top_mm + 0.5 * t.wall_height_mm;
    const auto face = caster.Cast(Vector3d(-20, 3, z), Vector3d(1, 0, 0));
    ASSERT_TRUE(face) << angle;
    const double expected_x = t.foot_x_mm + 0.5 * t.wall_height_mm / std::tan(DegToRad(angle));
    EXPECT_NEAR(face->p_W.x(), expected_x, 1e-6) << angle;
    EXPECT_NEAR(face->n_W.dot(t.WallNormal()), 1.0, 1e-9) << angle;
  }
}

// An overhanging wall (angle above 90) hides its face from above: a ray down just past the foot
// meets the wall's top, not the floor.
TEST(CornerTargetTest, AnOverhangHidesTheFloorBelowIt) {
  CornerTarget t;
  t.wall_angle_deg = 120;
  t.Check("test");
  const RayCaster caster(WorkpieceOf(t));
  const double top_x = t.foot_x_mm + t.wall_height_mm / std::tan(DegToRad(120));
  const auto hit = caster.Cast(Vector3d(0.5 * (top_x + t.foot_x_mm), 0, 200), Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->p_W.z(), t.floor_top_mm + t.wall_height_mm, 1e-9);
}

TEST(CornerTargetTest, BadFieldsAreRefusedByName) {
  auto message = [](CornerTarget t) {
    try {
      t.Check("study.yaml:3");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CornerTarget t;
  t.wall_angle_deg = 10;
  EXPECT_NE(message(t).find("wall_angle_deg"), std::string::npos) << message(t);
  t = {};
  t.wall_angle_deg = std::nan("");
  EXPECT_NE(message(t).find("wall_angle_deg"), std::string::npos);
  t = {};
  t.wall_height_mm = -1;
  EXPECT_NE(message(t).find("wall_height_mm"), std::string::npos);
  t = {};
  t.foot_x_mm = 44;  // the wall's back would leave the plate
  EXPECT_NE(message(t).find("must stand on the plate"), std::string::npos) << message(t);
  EXPECT_NE(message(t).find("study.yaml:3"), std::string::npos);
  EXPECT_EQ(message(CornerTarget{}), "no error");
}

}  // namespace
}  // namespace povscan
