// The adaptive strategy's planning steps on the step block (the paper's Fig. 3 wall), with the
// exact geometry as the model: the aimed pass geometry, the next-pass rule in stage 1, the
// detection of the wall's known occlusion, and the stage-2 set cover reaching it.

#include "planner/adaptive.h"

#include <gmock/gmock.h>

#include <cmath>

#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::planner {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

Workpiece StepBlock() {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  w.parts.push_back(BoxSolid{{-20, -40, 10}, {60, 40, 50}});
  return w;
}

robot::ScanParams Scan() {
  robot::ScanParams s;
  s.region_min = {-30, -40};
  s.region_max = {60, 40};
  s.standoff_mm = 150;
  return s;
}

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
  const RayCaster model(Workpiece{0.6, {m.ToMesh(-5)}});
  const auto hit = model.Cast(Vector3d(-22, 0, 100), Vector3d(0, 0, -1));
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->p_W.z(), 10, 1e-6);
}

TEST(AdaptivePlanTest, AimedPassLooksAtItsAimFromTheStandoff) {
  const Probe probe = test::PaperProbe();
  const PlanningContext ctx = MakeContext(probe, Scan(), AdaptiveParams{}, 50, 10);
  for (bool forward : {true, false})
    for (double lean : {-20.0, 0.0, 25.0}) {
      const robot::PassSpec p = AimedPass(ctx, 12, 150, lean, forward, 50, 100, 2);
      const RigidTransform X =
          robot::ProbePoseAlong(p.a, (p.b - p.a).normalized(), p.z_mm, p.tilt_deg);
      const Vector3d aim = X.translation() + 150 * X.linear().col(2);
      EXPECT_TRUE(test::CompareMatrices(Vector2d(aim.x(), aim.z()), Vector2d(12, 50), 1e-9))
          << forward << " " << lean;
      // Positive lean: the laser comes from the -x side, z_P points towards +x.
      EXPECT_NEAR(X.linear().col(2).x(), std::sin(lean * M_PI / 180), 1e-12);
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
  for (int i = 0;; ++i) {
    const auto p = Stage1Pass(ctx, i, last, prev);
    if (!p) break;
    if (i == 0) {
      EXPECT_NEAR(p->a.x(), -30 + ctx.fov.half_near_mm, 1e-9);
    } else {
      EXPECT_NEAR(p->a.x(), std::min(*last + ctx.fov.half_near_mm, 60 - 15.5), 1e-9);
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

}  // namespace
}  // namespace povscan::planner
