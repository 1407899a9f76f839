#include "robot/scan_size.h"

#include <gmock/gmock.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "robot/scan_path.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::robot {
namespace {

using ::testing::HasSubstr;

using test::ErrorOf;

ScanParams Scan() {
  ScanParams p;
  p.region_min = {-30, -40};
  p.region_max = {60, 40};
  p.standoff_mm = 150;
  p.speed_mm_s = 50;
  p.transit_speed_mm_s = 150;
  p.frame_rate_hz = 100;
  return p;
}

RotaryTable Table() {
  RotaryTable t;
  t.radius_mm = 150;
  return t;
}

// What the clearance check samples on a plan: every non-capturing move every 20 ms, both ends.
double PathSamplesOf(const ScanPlan& plan) {
  double n = 0;
  for (const Move& m : plan.moves) {
    n += static_cast<double>(m.waypoints.size() > 1 ? m.waypoints.size() : 0);
    const bool captures = std::find(m.capture.begin(), m.capture.end(), 1) != m.capture.end();
    if (!captures) n += std::ceil((m.t1 - m.t0) / kClearanceStepS + 0.5);
  }
  return n;
}

struct Variant {
  const char* name;
  void (*change)(ScanParams*);
  bool table;
};

const Variant kVariants[] = {
    {"default", [](ScanParams*) {}, false},
    {"along x", [](ScanParams* p) { p->pass_direction = PassAxis::kX; }, false},
    {"turn round", [](ScanParams* p) { p->turn_round = true; }, false},
    {"no acceleration limit", [](ScanParams* p) { p->acceleration_mm_s2 = 0; }, false},
    {"overlap 0.6, slow",
     [](ScanParams* p) {
       p->pass_overlap = 0.6;
       p->speed_mm_s = 7;
     },
     false},
    {"table angles",
     [](ScanParams* p) {
       p->table_angles = {0, 90, 200};
     },
     true},
    {"table angles, turning round",
     [](ScanParams* p) {
       p->table_angles = {0, -45};
       p->turn_round = true;
     },
     true},
};

TEST(ScanSizeTest, RasterPredictionIsThePlanItself) {
  for (const Variant& v : kVariants) {
    ScanParams p = Scan();
    v.change(&p);
    const std::optional<RotaryTable> table =
        v.table ? std::optional<RotaryTable>(Table()) : std::nullopt;
    const PlanSize size = PredictScanSize(p, 66, table);
    const ScanPlan plan = PlanScan(p, 50, 66, table);
    EXPECT_EQ(size.passes, plan.passes) << v.name;
    EXPECT_EQ(size.frames, static_cast<double>(plan.frames.size())) << v.name;
    EXPECT_NEAR(size.path_samples, PathSamplesOf(plan), 2 + 1e-3 * size.path_samples) << v.name;
    // And the passes themselves, as PlanPasses sees them.
    const PlanSize passes = PredictPassesSize(plan.pass_specs, LimitsOf(p, table), table);
    EXPECT_EQ(passes.frames, size.frames) << v.name;
    EXPECT_NEAR(passes.path_samples, size.path_samples, 2) << v.name;
  }
}

TEST(ScanSizeTest, SpiralPredictionBoundsThePlan) {
  for (double overlap : {0.2, 0.5}) {
    for (auto angles : {std::vector<double>{0}, std::vector<double>{0, 90}}) {
      ScanParams p = Scan();
      p.pattern = ScanPattern::kSpiral;
      p.pass_overlap = overlap;
      p.table_angles = angles;
      const std::optional<RotaryTable> table =
          angles.size() > 1 ? std::optional<RotaryTable>(Table()) : std::nullopt;
      const PlanSize size = PredictScanSize(p, 66, table);
      const ScanPlan plan = PlanScan(p, 50, 66, table);
      const double frames = static_cast<double>(plan.frames.size());
      EXPECT_EQ(size.passes, plan.passes);
      // Frames: the whole move's duration times the rate (frames off the region are skipped).
      EXPECT_GE(size.frames, frames);
      EXPECT_LE(size.frames, 1.6 * frames);
      EXPECT_NEAR(size.path_samples, PathSamplesOf(plan), 0.02 * size.path_samples);
    }
  }
}

// Values a user may type (or a fuzzer try) for a key that drives the size of a raster or spiral.
using MaybeTable = std::optional<RotaryTable>;
struct Hostile {
  const char* key;
  void (*set)(ScanParams*, MaybeTable*);
};

const Hostile kHostile[] = {
    {"scan.speed", [](ScanParams* p, MaybeTable*) { p->speed_mm_s = 1e-9; }},
    {"scan.speed", [](ScanParams* p, MaybeTable*) { p->speed_mm_s = 5e-324; }},  // denormal
    {"scan.frame_rate", [](ScanParams* p, MaybeTable*) { p->frame_rate_hz = 1e9; }},
    {"scan.frame_rate", [](ScanParams* p, MaybeTable*) { p->frame_rate_hz = 1e308; }},
    {"scan.pass_overlap", [](ScanParams* p, MaybeTable*) { p->pass_overlap = 0.999999; }},
    {"scan.pass_overlap",
     [](ScanParams* p, MaybeTable*) { p->pass_overlap = std::nextafter(1.0, 0.0); }},
    {"scan.region",
     [](ScanParams* p, MaybeTable*) {
       p->region_min = {-1e7, -1e7};
       p->region_max = {1e7, 1e7};
     }},
    {"scan.region",
     [](ScanParams* p, MaybeTable*) {
       p->region_min = {-1e308, -1};
       p->region_max = {1e308, 1};
     }},
    {"scan.acceleration", [](ScanParams* p, MaybeTable*) { p->acceleration_mm_s2 = 1e-12; }},
    {"scan.acceleration", [](ScanParams* p, MaybeTable*) { p->acceleration_mm_s2 = 5e-324; }},
    {"scan.transit_speed",
     [](ScanParams* p, MaybeTable* t) {
       *t = Table();  // the spiral's only transit is back to the centre for the next angle
       p->table_angles = {0, 90};
       p->transit_speed_mm_s = 1e-9;
     }},
    {"scan.table_angles",
     [](ScanParams* p, MaybeTable* t) {
       *t = Table();
       p->table_angles = {0, 1e300};
     }},
    {"scan.table_angles",
     [](ScanParams* p, MaybeTable* t) {
       *t = Table();
       p->table_angles.assign(20000, 0);
     }},
    {"table.speed",
     [](ScanParams* p, MaybeTable* t) {
       *t = Table();
       (*t)->speed_deg_s = 1e-9;
       p->table_angles = {0, 90};
     }},
    {"table.acceleration",
     [](ScanParams* p, MaybeTable* t) {
       *t = Table();
       (*t)->acceleration_deg_s2 = 1e-12;
       p->table_angles = {0, 90};
     }},
};

TEST(ScanSizeTest, EverySizeDrivingKeyIsRefusedBeforeAnythingIsBuilt) {
  for (ScanPattern pattern : {ScanPattern::kRaster, ScanPattern::kSpiral})
    for (const Hostile& h : kHostile) {
      ScanParams p = Scan();
      p.pattern = pattern;
      std::optional<RotaryTable> table;
      h.set(&p, &table);
      p.budget.sources = KeySources(LoadYamlString("scan: {}\n", "s.yaml"));
      const auto t0 = std::chrono::steady_clock::now();
      const std::string e = ErrorOf([&] { PlanScan(p, 50, 66, table); });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_THAT(e, HasSubstr(std::string("key '") + h.key + "'"))
          << NameOf(ScanPatternNames(), pattern) << ": " << e;
      EXPECT_THAT(e, HasSubstr("more than the limit of"))
          << NameOf(ScanPatternNames(), pattern) << ": " << e;
      EXPECT_LT(s, 5) << NameOf(ScanPatternNames(), pattern) << " "
                      << h.key;  // generous: it is microseconds
    }
}

TEST(ScanSizeTest, ALineTooNarrowForTheRegionIsTheProbesDoing) {
  ScanParams p = Scan();
  EXPECT_THAT(ErrorOf([&] { PlanScan(p, 50, 1e-6); }), HasSubstr("key 'probe'"));
}

TEST(ScanSizeTest, TheLimitIsTheBudgets) {
  ScanParams p = Scan();  // 2 passes of 166 frames
  p.budget.limits.frames = 300;
  EXPECT_THAT(ErrorOf([&] { PlanScan(p, 50, 66); }),
              HasSubstr("the plan needs 332 laser frames, more than the limit of 300"));
  p.budget.limits.frames = 332;
  EXPECT_EQ(PlanScan(p, 50, 66).frames.size(), 332u);
}

TEST(ScanSizeTest, MaxFramesStopsThePlannerThere) {
  for (ScanPattern pattern : {ScanPattern::kRaster, ScanPattern::kSpiral})
    for (const Variant& v : kVariants) {
      ScanParams p = Scan();
      p.pattern = pattern;
      v.change(&p);
      const std::optional<RotaryTable> table =
          v.table ? std::optional<RotaryTable>(Table()) : std::nullopt;
      ScanPlan whole = PlanScan(p, 50, 66, table);
      for (int n : {1, 2, 161, 170, static_cast<int>(whole.frames.size()) - 1}) {
        ScanPlan cut = whole;
        TruncatePlan(n, &cut);
        p.max_frames = n;
        const ScanPlan early = PlanScan(p, 50, 66, table);
        ASSERT_EQ(early.frames.size(), cut.frames.size())
            << NameOf(ScanPatternNames(), pattern) << " " << v.name << " " << n;
        EXPECT_EQ(early.moves.size(), cut.moves.size())
            << NameOf(ScanPatternNames(), pattern) << " " << v.name << " " << n;
        EXPECT_EQ(early.passes, cut.passes) << NameOf(ScanPatternNames(), pattern) << " " << v.name;
        EXPECT_NEAR(early.scan_time_s, cut.scan_time_s, 1e-12)
            << NameOf(ScanPatternNames(), pattern) << " " << v.name;
        EXPECT_NEAR(early.path_length_mm, cut.path_length_mm, 1e-9)
            << NameOf(ScanPatternNames(), pattern) << " " << v.name;
        for (size_t i = 0; i < early.frames.size(); ++i) {
          EXPECT_EQ(early.frames[i].time_s, cut.frames[i].time_s);
          EXPECT_TRUE(early.frames[i].X_WP.isApprox(cut.frames[i].X_WP, 1e-15));
        }
      }
    }
}

TEST(ScanSizeTest, MaxFramesNeverBuildsTheRest) {
  // 1.6e13 frames at 1e-9 mm/s: allowed by a raised limit, cut to 5; planned in microseconds and
  // without the memory the whole plan would take.
  ScanParams p = Scan();
  p.speed_mm_s = 1e-9;
  p.budget.limits.frames = 1e14;
  p.max_frames = 5;
  const ScanPlan plan = PlanScan(p, 50, 66);
  EXPECT_EQ(plan.frames.size(), 5u);
  EXPECT_EQ(plan.moves.size(), 1u);
  EXPECT_EQ(plan.passes, 2);
}

TEST(ScanSizeTest, PassesAreCheckedToo) {
  std::vector<PassSpec> passes(2);
  passes[1].a = {10, 0};
  passes[1].b = {10, 1e6};
  passes[1].speed_mm_s = 1e-3;
  const std::string e =
      ErrorOf([&] { PlanPasses(passes, MotionLimits{}, std::nullopt, WorkBudget{}); });
  EXPECT_THAT(e, HasSubstr("key 'scan.speed'"));
  EXPECT_THAT(e, HasSubstr("laser frames"));
}

}  // namespace
}  // namespace povscan::robot
