#include "core/work_limits.h"

#include <gmock/gmock.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "tests/test_utilities/error_of.h"

namespace povscan {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::Not;

using test::ErrorOf;

TEST(WorkLimitsTest, FlagRaisesOneLimit) {
  WorkLimits l;
  ParseWorkLimit("frames=2e7", "--limit", &l);
  EXPECT_EQ(l.frames, 2e7);
  EXPECT_EQ(l.renders, WorkLimits{}.renders);
  for (WorkKind k : AllWorkKinds()) {
    WorkLimits m;
    ParseWorkLimit(std::string(WorkKindName(k)) + "=123", "--limit", &m);
    EXPECT_EQ(m.Of(k), 123) << WorkKindName(k);
  }
}

TEST(WorkLimitsTest, FlagRefusesWhatIsNotAKindAndAPositiveNumber) {
  WorkLimits l;
  for (const char* bad : {"frames",
                          "frame=5",
                          "frames=",
                          "frames=0",
                          "frames=-1",
                          "frames=nan",
                          "frames=inf",
                          "frames=1e400",
                          "frames=12x",
                          "=5"}) {
    const std::string e = ErrorOf([&] { ParseWorkLimit(bad, "--limit", &l); });
    EXPECT_THAT(e, HasSubstr("--limit")) << bad;
  }
  EXPECT_EQ(l.frames, WorkLimits{}.frames);  // untouched
  EXPECT_THAT(ErrorOf([&] { ParseWorkLimit("frame=5", "--limit", &l); }),
              AllOf(HasSubstr("unknown limit 'frame'"), HasSubstr("frames | renders")));
}

TEST(WorkLimitsTest, KeySourcesNameTheFileLineAndKey) {
  const YamlNode root =
      LoadYamlString("scan:\n  region: { min: [0, 0], max: [1, 1] }\n  speed: 3\n", "s.yaml");
  const KeySources src(root);
  EXPECT_EQ(src.Of("scan.speed"), "s.yaml:3 key 'scan.speed'");
  EXPECT_EQ(src.Of("scan.region"), "s.yaml:2 key 'scan.region'");
  EXPECT_EQ(src.Of("scan.frame_rate"), "s.yaml key 'scan.frame_rate' (default)");
  EXPECT_TRUE(src.Has("scan.speed"));
  EXPECT_FALSE(src.Has("scan.frame_rate"));
  EXPECT_EQ(KeySources().Of("scan.speed"), "key 'scan.speed' (default)");
}

TEST(WorkLimitsTest, KeySourcesStopAtAFewLevelsAndAFewThousandKeys) {
  // An alias bomb: each level lists the one below ten times (10^6 leaves in a few lines).
  std::string text = "a0: &a0 [1, 2]\n";
  for (int i = 1; i <= 6; ++i) {
    text += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *a" : "*a") + std::to_string(i - 1);
    text += "]\n";
  }
  const KeySources src(LoadYamlString(text, "bomb.yaml"));  // returns: the walk is bounded
  EXPECT_TRUE(src.Has("a0"));
  EXPECT_TRUE(src.Has("a1[9][1]"));
  EXPECT_FALSE(src.Has("a6"));  // past the first few thousand keys
}

TEST(WorkLimitsTest, CheckWorkRefusesPastTheLimitWithOneLine) {
  WorkBudget b;
  b.sources = KeySources(LoadYamlString("scan:\n  speed: 1e-9\n", "s.yaml"));
  EXPECT_NO_THROW(CheckWork(b, WorkKind::kFrames, 5e5, "scan.speed"));
  const std::string e = ErrorOf([&] { CheckWork(b, WorkKind::kFrames, 1.6e13, "scan.speed"); });
  EXPECT_EQ(e,
            "s.yaml:2 key 'scan.speed': the plan needs 1.6e+13 laser frames, more than the limit "
            "of 500000 (raise it with --limit frames=N)");
  EXPECT_THAT(e, Not(HasSubstr("\n")));
  for (double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    EXPECT_THAT(ErrorOf([&] { CheckWork(b, WorkKind::kGridCells, bad, "scan.region"); }),
                HasSubstr("--limit grid_cells=N"));
  b.limits.frames = 2e13;
  EXPECT_NO_THROW(CheckWork(b, WorkKind::kFrames, 1.6e13, "scan.speed"));
}

struct Toy {
  double a{1}, b{1}, c{1};
};

TEST(WorkLimitsTest, DrivingKeyIsTheFirstResetThatFitsElseTheSmallestElseTheExtent) {
  const std::vector<SizeDriver<Toy>> drivers = {{"a", [](Toy* t) { t->a = 1; }},
                                                {"b", [](Toy* t) { t->b = 1; }},
                                                {"c", [](Toy* t) { t->c = 1; }}};
  auto size = [](const Toy& t) { return t.a * t.b * t.c; };
  EXPECT_EQ(DrivingKey(Toy{10, 1e6, 3}, drivers, size, 100), "b");   // the one that fits
  EXPECT_EQ(DrivingKey(Toy{10, 1e6, 3}, drivers, size, 1e9), "a");   // the first that fits
  EXPECT_EQ(DrivingKey(Toy{1e9, 1e6, 3}, drivers, size, 100), "a");  // none fits: the least
  // A NaN prediction counts as infinite: the reset that removes it wins.
  auto nan_unless_c = [](const Toy& t) {
    return t.c == 1 ? 5.0 : std::numeric_limits<double>::quiet_NaN();
  };
  EXPECT_EQ(DrivingKey(Toy{1, 1, 7}, drivers, nan_unless_c, 1), "c");
  // No reset shrinks it (every key at its default already, or a reset that grows it): the
  // caller's fallback (the extent), else the first.
  EXPECT_EQ(DrivingKey(Toy{1, 1, 1}, drivers, size, 0.5, "region"), "region");
  EXPECT_EQ(DrivingKey(Toy{1, 1, 1}, drivers, size, 0.5), "a");
  auto grows_if_a_reset = [](const Toy& t) { return t.a == 1 ? 1e6 : 1e3; };
  EXPECT_EQ(DrivingKey(Toy{0.5, 1, 1}, drivers, grows_if_a_reset, 1, "region"), "region");
  // A reset that shrinks it still wins over the fallback.
  EXPECT_EQ(DrivingKey(Toy{1e9, 1e6, 3}, drivers, size, 100, "region"), "a");
}

}  // namespace
}  // namespace povscan
