// The adaptive strategy's planning steps on the step block (the paper's Fig. 3 wall), with the
// exact geometry as the model: the aimed pass geometry, the next-pass rule in stage 1, the
// detection of the wall's known occlusion, and the stage-2 set cover reaching it.

#include "planner/adaptive.h"

#include <gmock/gmock.h>

#include <cmath>

#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"
#include "tests/test_utilities/step_block.h"

namespace povscan::planner {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

using test::StepBlock;

robot::ScanParams Scan() { return test::StepBlockScan(); }

TEST(HeightMapTest, HolesAreTheUnmeasuredAreas) {
  const Grid g = Grid::Over({-30, -10}, {30, 10}, {1, 1});
  EXPECT_EQ(g.nx, 60);
  EXPECT_EQ(g.ny, 20);
  cloud::PointCloud c;
  for (double x = -29.75; x < 30; x += 0.5)
    for (double y = -9.75; y < 10; y += 0.5) {
      if (x > -24 && x < -20) continue;  // a 4 mm strip nothing saw
      cloud::CloudPoint q;
      q.p_W = {x, y, x < -20 ? 10.0 : 50.0};
      c.push_back(q);
    }
  const HeightMap m = BuildHeightMap(c, g, 4);
  const auto holes = FindHoles(m);
  ASSERT_EQ(holes.size(), 1u);
  EXPECT_EQ(holes[0].cells.size(), 4u * 20u);
  EXPECT_NEAR(holes[0].min.x(), -23.5, 1e-9);
  EXPECT_NEAR(holes[0].max.x(), -20.5, 1e-9);
  EXPECT_DOUBLE_EQ(m.confidence[g.IndexOf(0, 0)], 1.0);
  EXPECT_DOUBLE_EQ(m.confidence[g.IndexOf(-22, 0)], 0.0);
  // The mesh fills the hole from its lower neighbour (the floor, beside the wall that hid it).
  const RayCaster model(Workpiece{0.6, {m.ToMesh(-5)}, {}});
  const auto hit = model.Cast(Vector3d(-22, 0, 100), Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->p_W.z(), 10, 1e-6);
}

TEST(HeightMapTest, MeshKeepsAStepAtTheCellEdgeAndASlopeSmooth) {
  // 2 mm cells along x, 1 mm along y; a wall at x = 0 between heights 35 and 10, and a 20 %
  // ramp beyond x = 20.
  const Grid g = Grid::Over({-20, -5}, {40, 5}, {2, 1});
  HeightMap m;
  m.grid = g;
  m.z.resize(g.Size());
  auto f = [](double x) { return x < 0 ? 35.0 : x < 20 ? 10.0 : 10 + 0.2 * (x - 20); };
  for (int k = 0; k < g.Size(); ++k) m.z[k] = f(g.Centre(k).x());
  m.count.assign(g.Size(), 1);
  m.confidence.assign(g.Size(), 1);
  const RayCaster model(Workpiece{0.6, {m.ToMesh(-5)}, {}});
  const Vector3d down(0, 0, -1);
  // Flat on both sides right up to the wall, which stands at the cell edge x = 0.
  for (double x : {-1.9, -0.1})
    EXPECT_NEAR(model.Cast(Vector3d(x, 0.3, 100), down)->p_W.z(), 35, 1e-4) << x;
  for (double x : {0.1, 1.9, 18.0})
    EXPECT_NEAR(model.Cast(Vector3d(x, 0.3, 100), down)->p_W.z(), 10, 1e-4) << x;
  const auto wall = model.Cast(Vector3d(10, 0.3, 20), Vector3d(-1, 0, 0));
  ASSERT_TRUE(wall);
  EXPECT_NEAR(wall->p_W.x(), 0, 1e-4);
  EXPECT_NEAR(wall->n_W.x(), 1, 1e-6);
  // The ramp is continuous (no steps between its cells), within a cell of its true height.
  for (double x = 22.5; x < 38; x += 0.7) {
    const auto hit = model.Cast(Vector3d(x, -0.2, 100), down);
    ASSERT_TRUE(hit) << x;
    EXPECT_NEAR(hit->p_W.z(), f(x), 0.2 * 1 + 1e-4) << x;
    EXPECT_GT(hit->n_W.z(), 0.97) << x;  // a 20 % slope, not a wall
  }
  // The mesh reaches the grid's edges: a ray just inside the border hits the top.
  EXPECT_NEAR(model.Cast(Vector3d(-19.95, 4.95, 100), down)->p_W.z(), 35, 1e-4);
  EXPECT_NEAR(model.Cast(Vector3d(39.95, -4.95, 100), down)->p_W.z(), f(39), 1.0);
}

TEST(AdaptivePlanTest, AimedPassLooksAtItsAimFromTheStandoff) {
  const Probe probe = test::PaperProbe();
  for (bool turn_round : {false, true}) {
    robot::ScanParams scan = Scan();
    scan.turn_round = turn_round;
    const PlanningContext ctx = MakeContext(probe, scan, AdaptiveParams{}, 50, 10);
    for (bool forward : {true, false})
      for (double lean : {-20.0, 0.0, 25.0}) {
        const robot::PassSpec p = AimedPass(ctx, 12, 150, lean, forward, 50, 100, 2);
        EXPECT_EQ(p.b.y() > p.a.y(), forward);
        // Only a probe that turns round faces -y on the way back.
        EXPECT_NEAR(robot::Heading(p).y(), turn_round && !forward ? -1 : 1, 1e-12);
        for (bool at_end : {false, true}) {
          const RigidTransform X = robot::PassPose(p, at_end);
          const Vector3d aim = X.translation() + 150 * X.linear().col(2);
          EXPECT_TRUE(test::CompareMatrices(Vector2d(aim.x(), aim.z()), Vector2d(12, 50), 1e-9))
              << forward << " " << lean;
          // Positive lean: the laser comes from the -x side, z_P points towards +x.
          EXPECT_NEAR(X.linear().col(2).x(), std::sin(lean * M_PI / 180), 1e-12);
        }
      }
  }
}

TEST(AdaptivePlanTest, Stage1FollowsTheNextPassRuleAndFindsTheWallShadow) {
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  std::vector<robot::PassSpec> passes;
  cloud::PointCloud points;
  std::optional<double> last;
  double prev = 0;
  // The block's top is 197 mm below the stage-1 passes: the trapezoid's corner at that depth is
  // the one the rule places (half width 15.5 + 126 / 171 * 26 mm).
  EXPECT_NEAR(ctx.params.stage1_standoff_mm, 197, 1e-9);
  const double half = 15.5 + (197 - 71) / (242.0 - 71) * 26;
  for (int i = 0;; ++i) {
    const auto p = Stage1Pass(ctx, i, last, prev);
    if (!p) break;
    if (i == 0) {
      EXPECT_NEAR(p->a.x(), -30 + half, 1e-9);
    } else {
      EXPECT_NEAR(p->a.x(), std::min(*last + half, 60 - half), 1e-9);
    }
    const Prediction pr = PredictPass(truth, ctx, *p, 0, true);
    ASSERT_FALSE(pr.cells.empty());
    last = pr.max_across;
    prev = p->a.x();
    passes.push_back(*p);
    for (const auto& q : pr.points) points.push_back({q});
    ASSERT_LT(i, 10);
  }
  EXPECT_GE(passes.size(), 2u);
  // The floor strip in the wall's laser shadow (x in about [-23.5, -20]) is the one occlusion.
  const Grid g1 = Stage1Grid(ctx);
  const auto holes = FindHoles(BuildHeightMap(points, g1), 2);
  ASSERT_GE(holes.size(), 1u);
  const Hole* shadow = nullptr;
  for (const auto& h : holes)
    if (h.max.x() < -19 && h.min.x() > -26 && h.max.y() - h.min.y() > 60) shadow = &h;
  ASSERT_NE(shadow, nullptr) << holes.size() << " holes, first at " << holes[0].min.transpose()
                             << " - " << holes[0].max.transpose();
  // A supplementary pass reaches it: it is predicted to measure most of its area.
  const auto supp = SupplementaryPass(truth, ctx, *shadow, g1);
  ASSERT_TRUE(supp);
  const Prediction sp = PredictPass(truth, ctx, *supp);
  const std::vector<char> mask = HoleMask(ctx, *shadow, g1);
  int in_hole = 0, hit = 0;
  for (int k = 0; k < ctx.grid.Size(); ++k) {
    in_hole += mask[k];
    hit += mask[k] && std::binary_search(sp.cells.begin(), sp.cells.end(), k);
  }
  ASSERT_GT(in_hole, 0);
  EXPECT_GT(hit, 0.8 * in_hole);
}

TEST(AdaptivePlanTest, OneSupplementaryPassServesTwoHolesInLine) {
  // Two stretches of the step block's wall shadow (the floor at x in [-23, -21]), 30 mm apart
  // along the wall: one pass along y over both is quicker than two and the transit between.
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  const Grid g = Grid::Over(Scan().region_min, Scan().region_max, {1, 1});
  auto hole = [&](double y0, double y1) {
    Hole h;
    h.min = {1e9, 1e9};
    h.max = {-1e9, -1e9};
    for (int k = 0; k < g.Size(); ++k) {
      const Eigen::Vector2d c = g.Centre(k);
      if (c.x() < -23 || c.x() > -21 || c.y() < y0 || c.y() > y1) continue;
      h.cells.push_back(k);
      h.min = h.min.cwiseMin(c);
      h.max = h.max.cwiseMax(c);
    }
    return h;
  };
  const std::vector<Hole> holes = {hole(-35, -20), hole(10, 25)};
  const auto merged = SupplementaryPasses(truth, ctx, holes, g, nullptr);
  ASSERT_EQ(merged.size(), 1u);
  const robot::PassSpec& p = merged[0];
  EXPECT_NEAR(p.a.x(), p.b.x(), 1e-9);  // along y, over both stretches
  EXPECT_LE(std::min(p.a.y(), p.b.y()), -35);
  EXPECT_GE(std::max(p.a.y(), p.b.y()), 25);
  // It measures at least 90 % of what each hole's own pass does there.
  const Prediction pm = PredictPass(truth, ctx, p);
  for (const Hole& h : holes) {
    const auto mask = HoleMask(ctx, h, g);
    const auto own = SupplementaryPass(truth, ctx, h, g);
    ASSERT_TRUE(own);
    const Prediction po = PredictPass(truth, ctx, *own);
    int n_own = 0, n_merged = 0;
    for (int k : po.cells) n_own += mask[k];
    for (int k : pm.cells) n_merged += mask[k];
    EXPECT_GT(n_own, 0);
    EXPECT_GE(n_merged, 0.9 * n_own);
  }
  // If the robot refuses every long pass, each hole keeps its own.
  const auto apart = SupplementaryPasses(truth, ctx, holes, g, [](const robot::PassSpec& q) {
    return (q.b - q.a).norm() > 40 ? std::string("refused") : std::string();
  });
  EXPECT_EQ(apart.size(), 2u);
}

TEST(AdaptivePlanTest, APredictionSkipsOnlyTheHitsThatChangeNothing) {
  // Without points to keep, PredictPoses does not test a hit whose cell is counted and whose
  // depth and across coordinate lie inside what is known; keeping points, it tests every hit.
  // Both must predict the same cells, across extent and depth range, on every kind of pass.
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  int passes = 0;
  for (double aim : {-35.0, -20.0, 0.0, 25.0, 55.0})
    for (double standoff : {110.0, 150.0, 190.0})
      for (double lean : {-20.0, 0.0, 10.0}) {
        const robot::PassSpec p = AimedPass(ctx, aim, standoff, lean, true, 50, 100, 2);
        const Prediction fast = PredictPass(truth, ctx, p),
                         full = PredictPass(truth, ctx, p, 0, true);
        ASSERT_FALSE(full.cells.empty()) << aim << " " << standoff << " " << lean;
        EXPECT_EQ(fast.cells, full.cells) << aim << " " << standoff << " " << lean;
        EXPECT_EQ(fast.max_across, full.max_across);
        EXPECT_EQ(fast.depth_min, full.depth_min);
        EXPECT_EQ(fast.depth_max, full.depth_max);
        EXPECT_GT(full.points.size(), fast.cells.size());  // hits the fast one need not test
        ++passes;
      }
  EXPECT_EQ(passes, 45);
}

TEST(AdaptivePlanTest, Stage2CoversWhatRasterPassesCannot) {
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  int vetted = 0;
  const CoverPlan plan = PlanStage2(truth, ctx, [&](const robot::PassSpec&) {
    ++vetted;
    return std::string();
  });
  ASSERT_FALSE(plan.passes.empty());
  EXPECT_GE(plan.covered_cells, 0.995 * plan.coverable_cells);
  EXPECT_GT(vetted, 0);
  const double predicted = PredictedCoverage(truth, ctx, PredictAll(truth, ctx, plan.passes));
  // The raster of the same region at 20 % overlap, untilted.
  robot::ScanParams s = Scan();
  const auto raster = robot::RasterPasses(s, 200, LineWidthAt(probe, 150));
  const double raster_cov = PredictedCoverage(truth, ctx, PredictAll(truth, ctx, raster));
  EXPECT_GT(predicted, raster_cov);
  EXPECT_GT(predicted, 0.99);
  // A pass refused by the vetting (reach, collision) is never chosen.
  const CoverPlan none =
      PlanStage2(truth, ctx, [](const robot::PassSpec&) { return std::string("refused"); });
  EXPECT_TRUE(none.passes.empty());
  EXPECT_GT(none.rejected, 0);
}

TEST(AdaptivePlanTest, Stage2CutsAPassToTheStripItAdds) {
  // The step block: from 5 mm inside the far range one pass's line spans the whole 80 mm top,
  // but the floor in front of the wall (x in [-30, -20]) is then out of range. A pass for that
  // floor strip is charged only the strip's length, not the region's 90 mm.
  const Probe probe = test::PaperProbe();
  const RayCaster truth(StepBlock());
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  const CoverPlan plan = PlanStage2(truth, ctx, nullptr);
  ASSERT_EQ(plan.passes.size(), 2u);
  EXPECT_GE(plan.covered_cells, 0.995 * plan.coverable_cells);
  const robot::PassSpec* strip = nullptr;
  for (const auto& p : plan.passes)
    if ((p.b - p.a).norm() < 30) strip = &p;
  ASSERT_NE(strip, nullptr) << "no short pass";
  EXPECT_NEAR(strip->a.y(), strip->b.y(), 1e-9);  // along x, over the floor strip
  EXPECT_GE(std::min(strip->a.x(), strip->b.x()), -30 - 1e-9);
  EXPECT_LE(std::max(strip->a.x(), strip->b.x()), -15);
  // The other pass spans the top (x in [-20, 60]) and is itself cut to it: it starts near the
  // wall, not at the region's edge x = -30.
  double length = 0;
  for (const auto& p : plan.passes) length += (p.b - p.a).norm();
  EXPECT_LT(length, 100) << "the top pass was not cut to the top";
  // The cut passes measure every cell the plan counts: the prediction of the passes as returned.
  std::vector<char> seen(ctx.grid.Size(), 0);
  for (const auto& pr : PredictAll(truth, ctx, plan.passes))
    for (int k : pr.cells) seen[k] = 1;
  int n = 0;
  for (char c : seen) n += c;
  EXPECT_GE(n, plan.covered_cells);
}

TEST(OrderPassesTest, LeastTransitTimeOverEveryOrderAndDirection) {
  // Four passes given out of order, two along y and two along x, one tilted.
  std::vector<robot::PassSpec> passes(4);
  passes[0].a = {40, -30}, passes[0].b = {40, 30};
  passes[1].a = {-40, -30}, passes[1].b = {-40, 30};
  passes[2].a = {-50, 20}, passes[2].b = {50, 20};
  passes[3].a = {0, -30}, passes[3].b = {0, 30};
  passes[3].tilt_deg = 20;
  for (auto& p : passes) p.z_mm = 200;
  robot::MotionLimits limits;
  limits.transit_speed_mm_s = 150;
  RigidTransform start = robot::ProbePoseAlong({-60, -40}, {0, 1}, 220, 0);
  for (bool turn_round : {false, true}) {
    const auto order = OrderPasses(passes, limits, turn_round, nullptr, start);
    ASSERT_EQ(order.size(), 4u);
    auto time_of = [&](const std::vector<robot::PassSpec>& seq) {
      double t = robot::TransitDuration(start, robot::PassPose(seq[0], false), limits);
      for (size_t i = 0; i + 1 < seq.size(); ++i)
        t += robot::TransitDuration(
            robot::PassPose(seq[i], true), robot::PassPose(seq[i + 1], false), limits);
      return t;
    };
    // Brute force: every permutation, each pass either way.
    std::vector<int> perm{0, 1, 2, 3};
    double best = 1e300;
    do {
      for (int dirs = 0; dirs < 16; ++dirs) {
        std::vector<robot::PassSpec> seq;
        for (int i = 0; i < 4; ++i)
          seq.push_back(dirs >> i & 1 ? robot::Reversed(passes[perm[i]], turn_round)
                                      : passes[perm[i]]);
        best = std::min(best, time_of(seq));
      }
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_NEAR(time_of(order), best, 1e-9) << turn_round;
    // Each pass appears once, with its line of sight.
    for (const auto& p : passes) {
      int n = 0;
      for (const auto& q : order) {
        const bool same =
            test::CompareMatrices(q.a, p.a, 1e-12) && q.tilt_deg == p.tilt_deg && !q.facing_back;
        const bool back = test::CompareMatrices(q.a, p.b, 1e-12) &&
                          test::CompareMatrices(q.b, p.a, 1e-12) &&
                          (turn_round ? q.tilt_deg == -p.tilt_deg && !q.facing_back
                                      : q.tilt_deg == p.tilt_deg && q.facing_back);
        n += same || back;
      }
      EXPECT_EQ(n, 1);
    }
  }
  // Refusing every pass run backwards leaves each one as given.
  const auto forward = OrderPasses(passes, limits, false, [](const robot::PassSpec& p) {
    return p.facing_back ? std::string("refused") : std::string();
  });
  for (const auto& q : forward) EXPECT_FALSE(q.facing_back);
}

TEST(AdaptivePlanTest, Stage2PassesMayRunAcrossTheScanDirection) {
  // A flat plate, 64 mm in x by 48 mm in y, with the scene's passes along y; the line is 55 mm
  // wide at the standoff. Untilted, passes along y need two, one pass along x covers it all.
  Workpiece plate;
  plate.parts.push_back(BoxSolid{{-80, -60, 0}, {80, 60, 10}});
  const RayCaster truth(plate);
  robot::ScanParams scan;
  scan.region_min = {-32, -24};
  scan.region_max = {32, 24};
  scan.standoff_mm = 150;
  scan.transit_speed_mm_s = 150;
  const Probe probe = test::PaperProbe();
  ASSERT_NEAR(2 * MakeFovTrapezoid(probe).HalfWidthAt(150), 55, 0.5);
  AdaptiveParams both;
  both.standoffs = {150};
  both.max_tilt_deg = 0;
  AdaptiveParams only_y = both;
  only_y.stage2_directions = Stage2Directions::kScan;
  auto accept = [](const robot::PassSpec&) { return std::string(); };
  const CoverPlan across = PlanStage2(truth, MakeContext(probe, scan, both, 10, 10), accept);
  const CoverPlan along = PlanStage2(truth, MakeContext(probe, scan, only_y, 10, 10), accept);
  ASSERT_EQ(across.passes.size(), 1u);
  EXPECT_NEAR(across.passes[0].a.y(), across.passes[0].b.y(), 1e-12);  // along x
  EXPECT_EQ(along.passes.size(), 2u);
  for (const auto& p : along.passes) EXPECT_NEAR(p.a.x(), p.b.x(), 1e-12);  // along y
  EXPECT_GE(across.covered_cells, 0.995 * across.coverable_cells);
  EXPECT_EQ(across.coverable_cells, across.target_cells);
  EXPECT_LT(across.predicted_time_s, along.predicted_time_s);
}

TEST(AdaptivePlanTest, Stage1RunsAlongTheRegionsLongerSide) {
  const Probe probe = test::PaperProbe();
  robot::ScanParams scan = Scan();  // 90 x 80 mm, passes along y
  EXPECT_EQ(Stage1Axis(MakeContext(probe, scan, AdaptiveParams{}, 50, 10)), 0);
  AdaptiveParams p;
  p.stage1_direction = Stage1Direction::kScan;
  EXPECT_EQ(Stage1Axis(MakeContext(probe, scan, p, 50, 10)), 1);
  p.stage1_direction = Stage1Direction::kX;
  scan.region_max = {0, 100};
  EXPECT_EQ(Stage1Axis(MakeContext(probe, scan, p, 50, 10)), 0);
  p.stage1_direction = Stage1Direction::kAuto;
  EXPECT_EQ(Stage1Axis(MakeContext(probe, scan, p, 50, 10)), 1);
}

}  // namespace
}  // namespace povscan::planner
