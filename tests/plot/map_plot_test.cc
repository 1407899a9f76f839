// Map plots: ticks, colours, and a drawn figure with its legend and axes.

#include "plot/map_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"

namespace povscan::plot {
namespace {

TEST(NiceTicks, StepsOfOneTwoOrFive) {
  EXPECT_EQ(NiceTicks(0, 100, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  const auto t = NiceTicks(-30, 60, 4);  // raw step 22.5 -> 50
  EXPECT_EQ(t, (std::vector<double>{0, 50}));
  const auto u = NiceTicks(-2, 2, 4);  // raw step 1
  EXPECT_EQ(u, (std::vector<double>{-2, -1, 0, 1, 2}));
  EXPECT_EQ(NiceTicks(3, 3).size(), 1u);  // a degenerate range still gets a tick
}

TEST(Viridis, EndsAndClamping) {
  const Rgb a = Viridis(0), b = Viridis(1);
  EXPECT_EQ(a.r, 68);
  EXPECT_EQ(a.b, 84);
  EXPECT_EQ(b.r, 253);
  EXPECT_EQ(b.g, 231);
  EXPECT_EQ(Viridis(-3).r, a.r);
  EXPECT_EQ(Viridis(7).g, b.g);
  EXPECT_EQ(Viridis(std::nan("")).r, a.r);
}

// Pixels of exactly `c` in `img`.
int Count(const cv::Mat& img, const Rgb& c) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const auto& p = img.at<cv::Vec3b>(y, x);
      n += p[2] == c.r && p[1] == c.g && p[0] == c.b;
    }
  return n;
}

TEST(MapPlot, DrawsCategoriesWithLegendAndAxes) {
  GridMap m;
  m.x_min = -10;
  m.y_min = 0;
  m.cell_x = m.cell_y = 1;
  m.nx = 20;
  m.ny = 10;
  m.values.assign(200, 0.f);
  for (int i = 0; i < 5; ++i) m.at(i, 0) = 1.f;  // five "missed" cells
  MapSpec spec;
  spec.title = "test map";
  const Rgb green{60, 170, 60}, red{220, 40, 40};
  spec.categories = {{"covered", green}, {"missed", red}};
  const auto png = EncodeMapPlot(m, spec);
  const cv::Mat img = cv::imdecode(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  // Equal scale: 20 x 10 mm fit into 760 x 600 px -> 38 px per mm, the map 760 x 380 px.
  const int green_px = Count(img, green), red_px = Count(img, red);
  EXPECT_GT(green_px, 195 * 38 * 38 * 9 / 10);  // the map's cells (a few under the frame line)
  EXPECT_GT(red_px, 5 * 38 * 38 * 8 / 10);
  // The legend's swatches (16 x 16, inside a grey frame) add their colour beyond the cells.
  EXPECT_GE(red_px, 14 * 14);
  EXPECT_GT(img.cols, 80 + 760);  // axes on the left, legend on the right
  EXPECT_GT(img.rows, 60 + 380);  // title above, ticks and the x label below
}

TEST(MapPlot, ContinuousWithEmptyCells) {
  GridMap m;
  m.nx = 4;
  m.ny = 3;
  m.values = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, NAN};
  MapSpec spec;
  spec.title = "heights";
  spec.scale_label = "z (mm)";
  const Rgb red{220, 40, 40};
  spec.empty = MapCategory{"unmeasured", red};
  const cv::Mat img = cv::imdecode(EncodeMapPlot(m, spec), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_GT(Count(img, Viridis(1)), 100);  // the highest cell and the top of the colour bar
  EXPECT_GT(Count(img, red), 100);         // the empty cell and its legend swatch
}

TEST(MapPlot, RefusesAGridWithoutCellsOrWithMismatchedValues) {
  GridMap m;
  EXPECT_THROW(EncodeMapPlot(m, {}), Error);
  m.nx = m.ny = 2;
  m.values = {1, 2, 3};
  EXPECT_THROW(EncodeMapPlot(m, {}), Error);
}

}  // namespace
}  // namespace povscan::plot
