#include "core/calibration_target.h"

#include <gmock/gmock.h>

#include "core/sheet_of_light_target.h"
#include "tests/test_utilities/error_of.h"

namespace povscan {
namespace {

using test::ErrorOf;
using ::testing::AllOf;
using ::testing::HasSubstr;

CalibrationTarget Board(const std::string& text) {
  return LoadCalibrationTarget(LoadYamlString(text, "t.yaml"));
}

SheetOfLightTarget Sheet(const std::string& text) {
  return LoadSheetOfLightTarget(LoadYamlString(text, "t.yaml"));
}

TEST(CalibrationTargetTest, TheDefaultsAndALargeButValidBoardLoad) {
  EXPECT_EQ(Board("{}").pitch_mm, 4);
  // 11 x 8 corners of 150 mm: a 1808 x 1358 mm plate, within the 2 m bound.
  const CalibrationTarget t = Board("{ pitch_mm: 150, margin_mm: 4 }");
  const auto [lo, hi] = t.PlateBox_T();
  EXPECT_NEAR((hi - lo).x(), 12 * 150 + 8, 1e-9);
  EXPECT_EQ(Sheet("{}").plate_length_mm, 70);
}

TEST(CalibrationTargetTest, ALengthBeyondTheBoundNamesItsKey) {
  for (const char* v : {"2000.5", "1e9", "1e308"}) {
    EXPECT_THAT(ErrorOf([&] { Board(std::string("{ pitch_mm: ") + v + " }"); }),
                AllOf(HasSubstr("t.yaml:1 key 'pitch_mm'"), HasSubstr("(0, 2000]")))
        << v;
    EXPECT_THAT(ErrorOf([&] { Sheet(std::string("{ plate_length_mm: ") + v + " }"); }),
                AllOf(HasSubstr("key 'plate_length_mm'"), HasSubstr("(0, 2000]")))
        << v;
  }
  EXPECT_THAT(ErrorOf([] { Sheet("{ pyramid_height_mm: 3000 }"); }),
              HasSubstr("key 'pyramid_height_mm'"));
}

TEST(CalibrationTargetTest, ABoardLargerThanTheBoundAsAWholeIsRefused) {
  // Every length within the bound, the plate of 11 x 8 squares of 200 mm is not.
  EXPECT_THAT(ErrorOf([] { Board("{ pitch_mm: 200 }"); }),
              AllOf(HasSubstr("2408 x 1808 mm"), HasSubstr("2000 mm")));
}

TEST(CalibrationTargetTest, ATargetPosedOutsideTheWorldNamesItsPose) {
  EXPECT_THAT(ErrorOf([] { Board("{ pose: { xyz: [-2e9, 0, 0] } }"); }),
              AllOf(HasSubstr("key 'pose'"), HasSubstr("outside the modelled world")));
  EXPECT_THAT(ErrorOf([] { Sheet("{ pose: { xyz: [0, 0, 999990] } }"); }),
              AllOf(HasSubstr("key 'pose'"), HasSubstr("outside the modelled world")));
  // Just inside: the sheet target's highest point (the 14 mm ramp) at 999 980 + 14 mm.
  EXPECT_NO_THROW(Sheet("{ pose: { xyz: [0, 0, 999980] } }"));
}

}  // namespace
}  // namespace povscan
