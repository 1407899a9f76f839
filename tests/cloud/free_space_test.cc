#include "cloud/free_space.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace povscan::cloud {
namespace {

using Eigen::Vector3d;

const Eigen::Hyperplane<double, 3> kSheet(Vector3d::UnitY(), 0.0);

// A probe looking straight down from (0, y, h) with its laser line along `line` (x_W or y_W):
// z_P = -z_W, y_P = z_P x x_P.
RigidTransform LookingDown(const Vector3d& line, double h, double y = 0) {
  const Vector3d z = -Vector3d::UnitZ();
  RigidTransform X = RigidTransform::Identity();
  X.linear() << line, z.cross(line), z;
  X.translation() = Vector3d(0, y, h);
  return X;
}

CloudPoint At(const Vector3d& p_W, uint32_t frame) {
  CloudPoint q;
  q.p_W = p_W;
  q.frame = frame;
  return q;
}

// A raster of frames k = 0, 1, ... looking down from 100 mm, sheets y_W = 0.5 k (tilted by t
// about z_P: y_W = 0.5 k - t x), each seeing the floor at z = height[k] for x in [-20, 20]; and a
// crossing frame (sheet x_W = 0) whose points are judged.
// With `zigzag`, every other frame flies the other way (laser line along -x_W, sheet normal
// reversed); `spacing` is the distance between the sheets.
struct Raster {
  std::vector<RigidTransform> poses;
  PointCloud cloud;
  explicit Raster(const std::vector<double>& height,
                  double t = 0,
                  bool zigzag = false,
                  double spacing = 0.5) {
    for (size_t k = 0; k < height.size(); ++k) {
      const double sign = zigzag && k % 2 ? -1 : 1;
      poses.push_back(LookingDown(sign * Vector3d::UnitX(), 100, spacing * k));
      for (int i = -200; i <= 200; ++i)
        cloud.push_back(At({0.1 * i, spacing * k - t * 0.1 * i, height[k]}, k));
    }
    poses.push_back(LookingDown(Vector3d::UnitY(), 100));
  }
  // The votes against a point of the crossing frame.
  int VotesAt(const Vector3d& p_W,
              const FreeSpaceParams& params = {},
              const Eigen::Hyperplane<double, 3>& sheet = kSheet) const {
    PointCloud c = cloud;
    c.push_back(At(p_W, static_cast<uint32_t>(poses.size() - 1)));
    return FreeSpaceVotes(c, poses, sheet, params).back();
  }
};

FreeSpaceParams Bracket(double mm) {
  FreeSpaceParams p;
  p.bracket_mm = mm;
  return p;
}

TEST(FreeSpaceTest, APointInFrontOfBothBracketingStripesIsInTheirFreeSpace) {
  const Raster flat({0, 0, 0, 0, 0});
  const FreeSpaceParams one_pair = Bracket(0.6);  // only the sheets at 0.5 and 1 bracket y = 0.75
  EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, one_pair), 1);      // a ghost 30 mm above the floor
  EXPECT_EQ(flat.VotesAt({0, 0.75, 0.2}, one_pair), 0);     // within the 0.3 mm margin
  EXPECT_EQ(flat.VotesAt({25, 0.75, 30}, one_pair), 0);     // beyond the stripes' ends
  EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, Bracket(0.4)), 0);  // sheets 0.5 mm apart
  EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, Bracket(1.2)), 3);  // (0.5, 1), (0, 1) and (0.5, 1.5)
  FreeSpaceParams tighter = one_pair;
  tighter.margin_mm = 0.1;
  EXPECT_EQ(flat.VotesAt({0, 0.75, 0.2}, tighter), 1);
  // The point's own frame never judges it: a point of frame 1 between sheets 0.5 and 1.
  PointCloud c = flat.cloud;
  c.push_back(At({0, 0.75, 30}, 1));
  EXPECT_EQ(FreeSpaceVotes(c, flat.poses, kSheet, Bracket(0.6)).back(), 0);
}

// The votes against a point of `r`'s frame `frame` itself (a raster's own point).
int OwnVotes(const Raster& r, uint32_t frame, const Vector3d& p_W, const FreeSpaceParams& p = {}) {
  PointCloud c = r.cloud;
  c.push_back(At(p_W, frame));
  return FreeSpaceVotes(c, r.poses, kSheet, p).back();
}

// The votes against a point of a frame added to `r`, looking down from (0, y, 100) with its line
// along x_W.
int VotesFrom(const Raster& r, double y, const Vector3d& p_W, const FreeSpaceParams& p = {}) {
  std::vector<RigidTransform> poses = r.poses;
  poses.push_back(LookingDown(Vector3d::UnitX(), 100, y));
  PointCloud c = r.cloud;
  c.push_back(At(p_W, static_cast<uint32_t>(poses.size() - 1)));
  return FreeSpaceVotes(c, poses, kSheet, p).back();
}

// A probe at `o` aimed at p_W (z_P towards it) with its laser line along x_W: its sheet holds
// both.
RigidTransform Aimed(const Vector3d& o, const Vector3d& p_W) {
  const Vector3d z = (p_W - o).normalized();
  RigidTransform X = RigidTransform::Identity();
  X.linear() << Vector3d::UnitX(), z.cross(Vector3d::UnitX()), z;
  X.translation() = o;
  return X;
}

// The votes against p_W as a point of a frame added to `r` at `o`, aimed at it (Aimed).
int VotesAimed(const Raster& r, const Vector3d& o, const Vector3d& p_W) {
  std::vector<RigidTransform> poses = r.poses;
  poses.push_back(Aimed(o, p_W));
  PointCloud c = r.cloud;
  c.push_back(At(p_W, static_cast<uint32_t>(poses.size() - 1)));
  return FreeSpaceVotes(c, poses, kSheet, {}).back();
}

TEST(FreeSpaceTest, APointBehindTheSurfaceBothSidesSeeAlongItsOwnRayIsOccluded) {
  // Sheets y = 0, 0.5, ..., 2 see a top at z = 5. A point 3 mm inside it, of a frame whose laser
  // ray reaches it along theirs, could only have been lit through that top: one vote (the
  // crossing frame from (0, 0, 100) and a raster frame from (0, 0.75, 100) alike).
  const Raster top({5, 5, 5, 5, 5});
  EXPECT_EQ(top.VotesAt({0, 0.75, 2}, Bracket(1.2)), 1);
  EXPECT_EQ(VotesFrom(top, 0.75, {0, 0.75, 2}), 1);
  EXPECT_EQ(VotesFrom(top, 0.75, {0, 0.75, 4.8}), 0);      // within the 0.3 mm margin
  EXPECT_EQ(top.VotesAt({0, 0.75, 30}, Bracket(1.2)), 3);  // in front: the bracketing pairs
  // A frame at (0, -50, 100) aimed at the point reaches it at 27 degrees to the sheets' rays: 3 mm
  // back along its ray it is 1.5 mm across, beyond the sheets about it. That top may not be in
  // its way; nothing is judged. From straight above, the same point is occluded.
  EXPECT_EQ(VotesAimed(top, {0, -50, 100}, {0, 0.75, 2}), 0);
  EXPECT_EQ(VotesAimed(top, {0, 0.75, 100}, {0, 0.75, 2}), 1);
  // Seen from below (a frame at (0, 0.75, -100) looking up), the top's underside is open to the
  // point's ray: rays the other way round never judge.
  EXPECT_EQ(VotesAimed(top, {0, 0.75, -100}, {0, 0.75, 4}), 0);
  // Both sides must see it: past the sheets' ends, or with the sheets of one side only, no.
  EXPECT_EQ(VotesFrom(top, 2.0, {0, 2.0, 2}), 0);
  EXPECT_EQ(VotesFrom(top, 0.75, {25, 0.75, 2}), 0);
  // Each side needs two sheets, the second at least half as far again beyond the first: with a
  // 0.6 mm bracket only y = 0.5 and 1 reach the point.
  EXPECT_EQ(VotesFrom(top, 0.75, {0, 0.75, 2}, Bracket(0.6)), 0);
  // A sheet through the point that finds it on its stripe vetoes: a slot 1 mm wide whose floor
  // sheet 1 alone sees.
  const Raster slot({5, 5, 0, 5, 5});
  EXPECT_EQ(top.VotesAt({0, 1, 2}, Bracket(1.2)), 1);
  EXPECT_EQ(slot.VotesAt({0, 1, 0}, Bracket(1.2)), 0);
}

TEST(FreeSpaceTest, ASheetFromElsewhereBesideThePointDoesNotJudgeIt) {
  // Another pass's frame, looking from 60 mm aside, has its sheet 0.1 um beside the point, the
  // nearest on that side. Its oblique ray meets a surface 25 mm up (a feature the point's own ray
  // passes beside), which would make that side uneven and clear the point. Its ray meets the
  // point's at 31 degrees, so it says nothing of what lies along the point's ray: the raster's
  // sheets judge.
  const Raster top({5, 5, 5, 5, 5});
  std::vector<RigidTransform> poses = top.poses;
  PointCloud c = top.cloud;
  RigidTransform aside = LookingDown(Vector3d::UnitX(), 100, 0.7501);
  aside.translation().x() = -60;
  poses.push_back(aside);
  for (int i = -200; i <= 200; ++i) c.push_back(At({0.1 * i, 0.7501, 30}, poses.size() - 1));
  poses.push_back(LookingDown(Vector3d::UnitX(), 100, 0.75));
  c.push_back(At({0, 0.75, 2}, poses.size() - 1));
  EXPECT_EQ(FreeSpaceVotes(c, poses, kSheet, {}).back(), 1);
}

TEST(FreeSpaceTest, AGlowBelowTheFloorBesideAWallIsOccludedButTheFootIsNot) {
  // A wall along the sheets rises between y = 1 and 1.5. A raster frame's own points at y = 1:
  // the floor at its foot is seen by the floor's sheets alike; the sheet's tail glowing on the
  // floor beyond, triangulated 1.2 mm below it, lies behind the floor on one side and the wall
  // on the other.
  const Raster wall({0, 0, 0, 10, 10});
  EXPECT_EQ(OwnVotes(wall, 2, {0, 1, 0}), 0);
  EXPECT_EQ(OwnVotes(wall, 2, {0, 1, -1.2}), 1);
  EXPECT_EQ(OwnVotes(wall, 3, {0, 1.5, 10}), 0);  // the wall's top edge
}

TEST(FreeSpaceTest, AStepsGapNoWiderThanTheBracketJudgesOcclusionByItsEnds) {
  // Past a rib's end the frames on its side see its top (z = 10, x <= 0) and then the floor
  // beyond its unseen face (z = 0, from x = w on): a gap at the laser angles between. A point of
  // frame 2 on the floor's side, triangulated 1.2 mm below the floor at x = 0.4, lies behind both
  // ends of a gap about 0.85 mm wide: its ray met the rib's top, its face or the floor first. A
  // 1.5 mm gap, wider than the bracket, says nothing.
  for (const double w : {0.85, 1.5}) {
    Raster rib({0, 0, 0, 10, 10});
    for (CloudPoint& q : rib.cloud)
      if (q.frame >= 3 && q.p_W.x() > 0) q.p_W.z() = 0;
    std::erase_if(rib.cloud, [&](const CloudPoint& q) {
      return q.frame >= 3 && q.p_W.x() > 0 && q.p_W.x() < w - 1e-9;
    });
    EXPECT_EQ(OwnVotes(rib, 2, {0.4, 1, -1.2}), w < 1.2 ? 1 : 0) << w;
    EXPECT_EQ(OwnVotes(rib, 2, {0.4, 1, 0}), 0) << w;  // the floor itself
  }
  // A gap whose ends lie at one range may hide a pit: a point on the floor of a pit 1 mm deep and
  // 0.85 mm wide that only its own frame sees is kept.
  Raster pit({0, 0, 0, 0, 0});
  std::erase_if(pit.cloud, [](const CloudPoint& q) {
    return q.frame >= 1 && q.frame <= 3 && q.p_W.x() > 0 && q.p_W.x() < 0.85 - 1e-9;
  });
  EXPECT_EQ(VotesFrom(pit, 0.75, {0.4, 0.75, -1}), 0);
  // Nor does a gap veto the free space it does not see: a point 5 mm above a floor whose sheet
  // y = 1 has a step's 0.85 mm gap there is in front of the sheets 0.5 and 1.5 that bracket it.
  Raster floor({0, 0, 0, 0, 0});
  for (CloudPoint& q : floor.cloud)
    if (q.frame == 2 && q.p_W.x() <= 0) q.p_W.z() = -2;
  std::erase_if(floor.cloud, [](const CloudPoint& q) {
    return q.frame == 2 && q.p_W.x() > 0 && q.p_W.x() < 0.85 - 1e-9;
  });
  EXPECT_EQ(floor.VotesAt({0.4, 0.9, 5}, Bracket(1.2)), 1);
}

TEST(FreeSpaceTest, TheApexOfAConcaveCreaseIsNotOccluded) {
  // A V groove along the sheets, 50 degree flanks (z = 1.2 |y - 1|): the sheets either side of
  // its apex see the flanks 0.6 mm nearer the laser, yet the apex is open to its own ray. Each
  // side slopes towards the point, so neither judges it.
  const Raster groove({1.2, 0.6, 0, 0.6, 1.2});
  EXPECT_EQ(OwnVotes(groove, 2, {0, 1, 0}), 0);
  // A groove with flat tops either side, 1.5 mm wide and 1.3 mm deep (60 degree flanks): the
  // nearest sheets see the flanks 0.87 mm up, the next ones the tops, 1.3 mm up.
  const Raster notch({1.3, 1.3, 1.3 * 0.5 / 0.75, 0, 1.3 * 0.5 / 0.75, 1.3, 1.3});
  EXPECT_EQ(OwnVotes(notch, 3, {0, 1.5, 0}), 0);
}

TEST(FreeSpaceTest, AGapJudgesNothingAndADepthJumpOnlyOutsideItsSpan) {
  Raster gap({0, 0, 0, 0, 0});
  std::erase_if(gap.cloud,
                [](const CloudPoint& q) { return q.frame == 1 && std::abs(q.p_W.x()) < 1; });
  EXPECT_EQ(gap.VotesAt({0, 0.75, 30}, Bracket(0.6)), 0);   // sheet 0.5 has a 2 mm hole at x = 0
  EXPECT_EQ(gap.VotesAt({-5, 0.75, 30}, Bracket(0.6)), 1);  // away from the hole: judged
  Raster jump({0, 0, 0, 0, 0});
  for (CloudPoint& q : jump.cloud)
    if (q.frame == 1 && q.p_W.x() > 0) q.p_W.z() = 5;  // sheet 0.5 steps up at x = 0
  // Across the jump the first surface lies between z = 0 and z = 5: a point above both is in
  // front, one between them is not judged, one below both is behind.
  EXPECT_EQ(jump.VotesAt({0.05, 0.75, 30}, Bracket(0.6)), 1);
  EXPECT_EQ(jump.VotesAt({0.05, 0.75, 5.5}, Bracket(0.6)), 1);
  EXPECT_EQ(jump.VotesAt({0.05, 0.75, 4.5}, Bracket(0.6)), 0);
  EXPECT_EQ(jump.VotesAt({-5, 0.75, 30}, Bracket(0.6)), 1);  // away from the jump: judged
  // Within the margin of the jump's far side or behind it, the point is not in front: sheet 0.5
  // vetoes the pair (0, 1) over a deep floor.
  Raster deep({-10, 0, -10, -10, -10});
  for (CloudPoint& q : deep.cloud)
    if (q.frame == 1 && q.p_W.x() > 0) q.p_W.z() = -5;  // sheet 0.5 steps down at x = 0
  EXPECT_EQ(deep.VotesAt({0.05, 0.5, -4.9}, Bracket(1.2)), 0);
}

TEST(FreeSpaceTest, ASteepContinuousSlopeIsInterpolatedAndVetoes) {
  // Sheet 0.5 sees a slope z = 4 + 0.8 x (39 degrees) over the floor the others see: within
  // continuity_mm across of a ray its samples span 0.8 mm of range but lie on a line, so the
  // stripe is interpolated, and a good point on it, between sheets 0.5 and 1, is vetoed by 0.5.
  Raster slope({0, 4, 0, 0, 0});
  for (CloudPoint& q : slope.cloud)
    if (q.frame == 1) q.p_W.z() = 4 + 0.8 * q.p_W.x();
  EXPECT_EQ(slope.VotesAt({0, 0.6, 4}, Bracket(1.2)), 0);
  EXPECT_EQ(slope.VotesAt({0, 0.6, 8}, Bracket(1.2)), 3);  // above the slope: no veto
}

TEST(FreeSpaceTest, AFaceAlongTheRaysIsJudgedByAllItsSamplesNearThePoint) {
  // A step up by 10 mm at x = 0 whose wall runs along the laser's central rays: each sheet's
  // samples on it, 0.25 mm apart in z, fall in an order of angle that their noise decides (here
  // the lower 16 just right of x = 0, the others just left). About a point on the wall, the two
  // samples next to its angle (z = 4 and z = 0) lie behind it; the wall's top samples do not.
  Raster wall({0, 0, 0, 0, 0});
  for (CloudPoint& q : wall.cloud)
    if (q.p_W.x() > 0) q.p_W.z() = 10;
  for (uint32_t k = 0; k < 5; ++k)
    for (int i = 0; i <= 40; ++i)
      wall.cloud.push_back(At({(i < 16 ? 1 : -1) * 0.001 * (i + 1), 0.5 * k, 0.25 * i}, k));
  EXPECT_EQ(wall.VotesAt({-0.0005, 0.75, 5}, Bracket(0.6)), 0);   // on the wall
  EXPECT_EQ(wall.VotesAt({-0.0005, 0.75, 12}, Bracket(0.6)), 1);  // above its top
  // 0.15 mm off the wall, between two floor samples: the wall's samples within continuity_mm
  // across of its ray rise in front of it.
  EXPECT_EQ(wall.VotesAt({-0.15, 0.75, 5}, Bracket(0.6)), 0);
}

TEST(FreeSpaceTest, AStepBetweenTheSheetsKeepsItsEdgeWallAndFoot) {
  const Raster step({0, 0, 5, 5, 5});  // up by 5 mm between the sheets at 0.5 and 1
  for (const FreeSpaceParams& p : {Bracket(0.6), Bracket(1.2)}) {
    EXPECT_EQ(step.VotesAt({0, 0.85, 5}, p), 0);    // the top edge: on the upper stripe
    EXPECT_EQ(step.VotesAt({0, 0.75, 2.5}, p), 0);  // the wall: between both
    EXPECT_EQ(step.VotesAt({0, 0.65, 0}, p), 0);    // the foot: on the lower stripe
  }
  EXPECT_EQ(step.VotesAt({0, 0.75, 30}, Bracket(0.6)), 1);  // a ghost above the step
  EXPECT_EQ(step.VotesAt({0, 0.25, 3}, Bracket(0.6)), 1);   // a ghost 3 mm above the low floor
  EXPECT_EQ(step.VotesAt({0, 1.25, 2}, Bracket(0.6)), 0);  // inside the high part: one sheet a side
}

TEST(FreeSpaceTest, ASheetBetweenTheBracketingPairThatDisagreesVetoesIt) {
  // The sheet at y = 0.5 sees a bump 4 mm high; the others the floor.
  const Raster bump({0, 4, 0, 0, 0});
  EXPECT_EQ(bump.VotesAt({0, 0.75, 2}, Bracket(1.2)), 0);  // (0, 1) vetoed by 0.5
  EXPECT_EQ(bump.VotesAt({0, 0.5, 2}, Bracket(1.2)), 0);   // on 0.5 itself: vetoes (0, 1)
  EXPECT_EQ(bump.VotesAt({0, 0.75, 5}, Bracket(1.2)), 3);  // above the bump: no veto
  EXPECT_EQ(bump.VotesAt({0, 0.5, 5}, Bracket(1.2)), 1);   // (0, 1), 0.5 agreeing
}

TEST(FreeSpaceTest, ACalibratedTiltedSheetIsFollowed) {
  // Sheets tilted by 3 degrees about z_P (y_P = tan(3 deg) x_P, as a calibration may find) over a
  // step between k = 1 and 2. A good point on the top, 0.2 mm from sheet 2, lies 0.5 mm off the
  // untilted sheets, where sheets 0 and 1 would bracket it over the low floor.
  const double t = std::tan(3 * M_PI / 180);
  const Eigen::Hyperplane<double, 3> tilted(Vector3d(-t, 1, 0).normalized(), 0.0);
  const Raster step({0, 0, 5, 5, 5}, t);
  const Vector3d good(10, 0.8 - 10 * t, 5);
  EXPECT_EQ(step.VotesAt(good, Bracket(0.6), tilted), 0);
  EXPECT_EQ(step.VotesAt(good, Bracket(0.6), kSheet), 1);  // the untilted sheet is wrong
}

TEST(FreeSpaceTest, SheetsFlownBothWaysJudgeAlike) {
  for (bool zigzag : {false, true}) {
    const Raster flat({0, 0, 0, 0, 0}, 0, zigzag);
    EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, Bracket(0.6)), 1) << zigzag;
    EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, Bracket(1.2)), 3) << zigzag;
    const Raster bump({0, 4, 0, 0, 0}, 0, zigzag);
    EXPECT_EQ(bump.VotesAt({0, 0.75, 2}, Bracket(1.2)), 0) << zigzag;  // vetoed by 0.5
    EXPECT_EQ(bump.VotesAt({0, 0.75, 5}, Bracket(1.2)), 3) << zigzag;
  }
}

TEST(FreeSpaceTest, WideBracketsFindTheirSheetsAcrossCellBoundaries) {
  // Sheets 1.4 mm apart, bracket 3 mm: cells of 6 mm. Points at x across cell boundaries.
  const Raster flat({0, 0, 0}, 0, false, 1.4);
  const Raster bump({0, 4, 0}, 0, false, 1.4);
  for (double x : {-12.02, -6.01, -5.99, -0.01, 0.01, 5.99, 6.01, 11.97}) {
    EXPECT_EQ(flat.VotesAt({x, 2.1, 30}, Bracket(3)), 2) << x;  // (1.4, 2.8) and (0, 2.8)
    EXPECT_EQ(flat.VotesAt({x, 1.4 + 0.01, 30}, Bracket(3)), 2)
        << x;                                                  // the same: 1.4 agrees, no veto
    EXPECT_EQ(bump.VotesAt({x, 2.1, 2}, Bracket(3)), 0) << x;  // 2 mm behind sheet 1.4's stripe
    EXPECT_EQ(bump.VotesAt({x, 0.7, 2}, Bracket(3)), 0) << x;
  }
}

TEST(FreeSpaceTest, AVetoingSheetIsFoundFarBehindItsStripe) {
  // Sheets 2 mm apart, bracket 5 mm (cells of 10 mm): the middle sheet's stripe lies 10 mm from
  // its laser, the outer ones' 150 mm. Points 95 mm behind the middle stripe, in front of the
  // outer two: the middle sheet must be found everywhere along them to veto the pair.
  const Raster r({-50, 90, -50}, 0, false, 2.0);
  for (double x = -15; x <= 15; x += 0.25) EXPECT_EQ(r.VotesAt({x, 3, -5}, Bracket(5)), 0) << x;
  const Raster open({-50, -50, -50}, 0, false, 2.0);
  EXPECT_EQ(open.VotesAt({0, 3, -5}, Bracket(5)), 2);  // (2, 4) and (0, 4): no veto
}

TEST(FreeSpaceTest, BadPointsAndDenseFramesAreBounded) {
  Raster flat({0, 0, 0, 0, 0});
  flat.cloud.push_back(At({std::nan(""), 0.5, 0}, 1));
  flat.cloud.push_back(At({1e12, 0.5, 0}, 1));
  EXPECT_EQ(flat.VotesAt({0, 0.75, 30}, Bracket(0.6)), 1);
  PointCloud c = flat.cloud;
  const std::vector<int> v = FreeSpaceVotes(c, flat.poses, kSheet, {});
  for (int n : v) EXPECT_EQ(n, 0);
  // 600 frames on two sheets (300 each, at y = 0.5 and 1): a cell lists at most 64 of them and
  // at most the 64 nearest sheets judge, so at most 32 x 32 pairs.
  Raster dense(std::vector<double>(600, 0.0), 0, false, 0.0);
  for (size_t k = 0; k < dense.poses.size() - 1; ++k) {
    const double y = k % 2 ? 1.0 : 0.5;
    dense.poses[k].translation().y() = y;
    for (CloudPoint& q : dense.cloud)
      if (q.frame == k) q.p_W.y() = y;
  }
  const int n = dense.VotesAt({0, 0.75, 30}, Bracket(0.6));
  EXPECT_GE(n, 1);
  EXPECT_LE(n, 32 * 32);
}

TEST(FreeSpaceTest, RejectionCountsAndJudgesAgainstTheTruth) {
  const Raster flat({0, 0, 0, 0, 0});
  PointCloud c = flat.cloud;
  const size_t n = c.size();
  const uint32_t crossing = static_cast<uint32_t>(flat.poses.size() - 1);
  c.push_back(At({0, 0.75, 30}, crossing));  // in free space
  c.push_back(At({0, 0.75, -3}, crossing));  // behind: not judged
  c.push_back(At({0, 0.75, 0}, crossing));   // on the floor
  std::vector<double> errors(c.size(), 0.01);
  errors[n] = 30;
  errors[n + 1] = 3;
  errors[3] = std::nan("");  // an outlier (no surface) the check cannot see
  PointCloud rejected;
  const FreeSpaceParams p = Bracket(0.6);
  const FreeSpaceStats st = RejectInFreeSpace(flat.poses, kSheet, p, errors, 0.5, &c, &rejected);
  EXPECT_TRUE(st.ran);
  EXPECT_EQ(st.checked, n + 3);
  EXPECT_EQ(st.rejected, 1u);
  EXPECT_EQ(c.size(), n + 2);
  EXPECT_DOUBLE_EQ(c.back().p_W.z(), 0);
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_DOUBLE_EQ(rejected[0].p_W.z(), 30);
  EXPECT_EQ(st.right, 1u);
  EXPECT_EQ(st.outliers, 3u);
  EXPECT_DOUBLE_EQ(st.Precision(), 1.0);
  EXPECT_DOUBLE_EQ(st.Recall(), 1.0 / 3);
  // min_votes 2: one pair's word is not enough.
  PointCloud d = flat.cloud;
  d.push_back(At({0, 0.75, 30}, crossing));
  FreeSpaceParams two = p;
  two.min_votes = 2;
  EXPECT_EQ(RejectInFreeSpace(flat.poses, kSheet, two, {}, 0.5, &d, nullptr).rejected, 0u);
  EXPECT_EQ(RejectInFreeSpace(flat.poses, kSheet, p, {}, 0.5, &d, nullptr).rejected, 1u);
  FreeSpaceParams off;
  off.enabled = false;
  const size_t before = d.size();
  EXPECT_FALSE(RejectInFreeSpace(flat.poses, kSheet, off, {}, 0.5, &d, nullptr).ran);
  EXPECT_EQ(d.size(), before);
  EXPECT_THROW(RejectInFreeSpace(flat.poses, kSheet, p, {1.0}, 0.5, &d, nullptr), Error);
  d.push_back(At({0, 0, 0}, 17));  // a frame without a pose
  EXPECT_THROW(FreeSpaceVotes(d, flat.poses, kSheet, p), Error);
}

// In a stream a frame is judged by the frames of its own pass, and of the pass before, whose
// sheets come within the bracket of its points, at most kStreamFrames of each; judging a range
// of points gives the same votes as judging them all.
TEST(FreeSpaceTest, AStreamJudgesAFrameByItsPassAndThePassBefore) {
  const Raster flat(std::vector<double>(7, 0.0));  // sheets y = 0, 0.5, ..., 3
  const std::vector<int> pass = {0, 0, 0, 0, 1, 1, 1, 2};
  std::vector<bool> usable(pass.size(), true);
  auto points = [&](uint32_t k) {
    PointCloud c;
    for (const auto& q : flat.cloud)
      if (q.frame == k) c.push_back(q);
    return c;
  };
  using F = std::vector<uint32_t>;
  const FreeSpaceParams p = Bracket(1.2);
  const StreamFrames frames(flat.poses, pass, usable, kSheet, p, 401);
  StreamJudges s = frames.JudgesOf(points(2), 2);
  EXPECT_EQ(s.frames, (F{0, 1, 3}));  // y = 2 is within 1.2 mm of y = 1 too, but flown after
  EXPECT_EQ(s.last, 3u);
  s = frames.JudgesOf(points(4), 4);
  EXPECT_EQ(s.frames, (F{2, 3, 5, 6}));  // y = 1 and 1.5 of the pass before
  EXPECT_EQ(s.last, 6u);
  s = frames.JudgesOf(points(6), 6);
  EXPECT_EQ(s.frames, (F{4, 5}));
  EXPECT_EQ(s.last, 6u);  // the last frame of its pass: judged once it is in
  s = frames.JudgesOf({}, 5);
  EXPECT_TRUE(s.frames.empty());
  EXPECT_EQ(s.last, 5u);
  for (uint32_t k = 0; k < pass.size(); ++k) EXPECT_EQ(frames.Earliest(k), k < 7 ? 0u : 4u) << k;
  EXPECT_TRUE(StreamFrames(flat.poses, pass, usable, kSheet, Bracket(0.4), 401)
                  .JudgesOf(points(2), 2)
                  .frames.empty());
  // A frame whose pose failed judges nothing; a pass whose points could outgrow the stream's
  // memory judges only itself.
  std::vector<bool> no3 = usable;
  no3[3] = false;
  s = StreamFrames(flat.poses, pass, no3, kSheet, p, 401).JudgesOf(points(2), 2);
  EXPECT_EQ(s.frames, (F{0, 1}));
  EXPECT_EQ(s.last, 2u);
  const StreamFrames huge(flat.poses, pass, usable, kSheet, p, 100'000'000);
  EXPECT_EQ(huge.JudgesOf(points(4), 4).frames, (F{5, 6}));
  EXPECT_EQ(huge.Earliest(4), 4u);  // nothing of pass 0 is kept for pass 1
  EXPECT_EQ(huge.Earliest(7), 7u);
  // 300 frames on one sheet, in passes of 200 and 100: at most kStreamFrames of each.
  const Raster dense(std::vector<double>(300, 0.0), 0, false, 0.0);
  std::vector<int> two(dense.poses.size(), 0);
  for (size_t k = 200; k < two.size(); ++k) two[k] = 1;
  two.back() = 2;  // the crossing frame
  PointCloud c250;
  for (const auto& q : dense.cloud)
    if (q.frame == 250) c250.push_back(q);
  const StreamFrames d(dense.poses, two, std::vector<bool>(two.size(), true), kSheet, p, 401);
  s = d.JudgesOf(c250, 250);
  EXPECT_EQ(s.frames.size(), 3u * kStreamFrames);  // 234-266 but 250, and 16 of 0-199
  EXPECT_EQ(s.last, 250u + kStreamFrames);
  EXPECT_THROW(d.JudgesOf(c250, 400), Error);
  EXPECT_THROW(StreamFrames(dense.poses, pass, usable, kSheet, p, 401), Error);
  // The range variant.
  PointCloud c = flat.cloud;
  c.push_back(At({0, 0.75, 30}, 7));
  c.push_back(At({0, 0.75, 0}, 7));
  const std::vector<int> all = FreeSpaceVotes(c, flat.poses, kSheet, Bracket(0.6));
  const std::vector<int> tail =
      FreeSpaceVotes(c, flat.poses, kSheet, Bracket(0.6), c.size() - 2, 2);
  ASSERT_EQ(tail.size(), 2u);
  EXPECT_EQ(tail[0], all[all.size() - 2]);
  EXPECT_EQ(tail[0], 1);
  EXPECT_EQ(tail[1], 0);
  EXPECT_THROW(FreeSpaceVotes(c, flat.poses, kSheet, p, c.size() - 1, 2), Error);
}

TEST(FreeSpaceTest, LoadsItsParametersStrictly) {
  const FreeSpaceParams p = LoadFreeSpaceParams(
      LoadYamlString("{ bracket_mm: 0.6, margin_mm: 0.5, continuity_mm: 1, min_votes: 2 }"));
  EXPECT_TRUE(p.enabled);
  EXPECT_DOUBLE_EQ(p.bracket_mm, 0.6);
  EXPECT_DOUBLE_EQ(p.margin_mm, 0.5);
  EXPECT_DOUBLE_EQ(p.continuity_mm, 1);
  EXPECT_EQ(p.min_votes, 2);
  EXPECT_FALSE(LoadFreeSpaceParams(LoadYamlString("false")).enabled);
  EXPECT_FALSE(LoadFreeSpaceParams(LoadYamlString("{ enabled: false }")).enabled);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ margin: 1 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ margin_mm: -1 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ bracket_mm: 0 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ bracket_mm: 10.5 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ continuity_mm: 3 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ margin_mm: 0 }")), Error);
  EXPECT_TRUE(LoadFreeSpaceParams(LoadYamlString("true")).enabled);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ continuity_mm: .nan }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("{ min_votes: 0 }")), Error);
  EXPECT_THROW(LoadFreeSpaceParams(LoadYamlString("maybe")), Error);
}

}  // namespace
}  // namespace povscan::cloud
