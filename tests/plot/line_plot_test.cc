// Line plots: a series' colour and its dashes, counted on the written PNG.

#include "plot/line_plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

namespace povscan::plot {
namespace {

// Pixels of the palette's colour `bgr` (exactly, as drawn without antialiasing at its core).
int CountColour(const cv::Mat& img, const cv::Vec3b& bgr) {
  int n = 0;
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) n += img.at<cv::Vec3b>(r, c) == bgr;
  return n;
}

cv::Mat Draw(const PlotSeries& s, const std::string& name) {
  const auto file = std::filesystem::path(::testing::TempDir()) / name;
  WriteLinePlot({s}, PlotSpec{}, file);
  return cv::imread(file.string(), cv::IMREAD_COLOR);
}

// A dashed line covers about 8/14 of the pixels of the solid one; the chosen palette entry
// (the third, green) colours it instead of the series' own (the first, blue).
TEST(LinePlotTest, DashedSeriesInTheirChosenColour) {
  PlotSeries s;
  s.label = "a";
  s.x = {0, 1, 2};
  s.y = {0, 1, 0};
  s.colour = 2;
  const cv::Vec3b green(44, 160, 44), blue(180, 119, 31);
  const cv::Mat solid = Draw(s, "solid.png");
  s.dashed = true;
  const cv::Mat dashed = Draw(s, "dashed.png");
  const int n_solid = CountColour(solid, green), n_dashed = CountColour(dashed, green);
  EXPECT_GT(n_solid, 1000);
  EXPECT_EQ(CountColour(solid, blue), 0);
  // Markers are drawn solid in both; the lines' share sets the ratio.
  EXPECT_GT(n_dashed, 0.45 * n_solid);
  EXPECT_LT(n_dashed, 0.8 * n_solid);
}

}  // namespace
}  // namespace povscan::plot
