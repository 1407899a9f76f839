#include "plot/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::plot {

namespace {
const cv::Scalar kColours[] = {{180, 119, 31},
                               {14, 127, 255},
                               {44, 160, 44},
                               {40, 39, 214},
                               {189, 103, 148},
                               {75, 86, 140},
                               {194, 119, 227},
                               {127, 127, 127},
                               {34, 189, 188},
                               {207, 190, 23}};
constexpr int kNumColours = sizeof(kColours) / sizeof(kColours[0]);

// A line from a to b, solid or in dashes of 8 px with gaps of 6 px.
void DrawSegment(cv::Mat* img, cv::Point a, cv::Point b, const cv::Scalar& c, bool dashed) {
  if (!dashed) {
    cv::line(*img, a, b, c, 2, cv::LINE_AA);
    return;
  }
  const cv::Point2d d = cv::Point2d(b - a);
  const double length = std::hypot(d.x, d.y);
  if (length == 0) return;
  for (double s = 0; s < length; s += 14) {
    const double e = std::min(length, s + 8);
    cv::line(*img,
             cv::Point2d(a) + d * (s / length),
             cv::Point2d(a) + d * (e / length),
             c,
             2,
             cv::LINE_AA);
  }
}

std::string Tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}
}  // namespace

void WriteLinePlot(const std::vector<PlotSeries>& series,
                   const PlotSpec& spec,
                   const std::filesystem::path& png) {
  cv::Mat img(spec.height, spec.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 90, right = 230, top = 50, bottom = 70;
  const cv::Rect area(left, top, spec.width - left - right, spec.height - top - bottom);
  auto fy = [&](double y) { return spec.log_y ? std::log10(y) : y; };
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (spec.log_y && !(s.y[i] > 0)) continue;
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, fy(s.y[i]));
      y1 = std::max(y1, fy(s.y[i]));
    }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 == x0) x1 = x0 + 1;
  if (spec.log_y) {
    y0 = std::floor(y0);
    y1 = std::ceil(y1);
  } else {
    y0 = std::min(0.0, y0);
    y1 = y1 + 0.05 * (y1 - y0);
  }
  if (y1 == y0) y1 = y0 + 1;
  auto px = [&](double x, double y) {
    return cv::Point(
        area.x + static_cast<int>((x - x0) / (x1 - x0) * area.width),
        area.y + area.height - static_cast<int>((fy(y) - y0) / (y1 - y0) * area.height));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::rectangle(img, area, cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 5; ++i) {  // x ticks
    const double x = x0 + (x1 - x0) * i / 5;
    const int X = area.x + area.width * i / 5;
    cv::line(img, {X, area.y + area.height}, {X, area.y + area.height + 5}, cv::Scalar(0, 0, 0));
    cv::putText(img, Tick(x), {X - 15, area.y + area.height + 22}, font, 0.45, cv::Scalar(0, 0, 0));
  }
  const int y_ticks = spec.log_y ? static_cast<int>(y1 - y0) : 5;
  for (int i = 0; i <= y_ticks; ++i) {
    const double y = y0 + (y1 - y0) * i / y_ticks;
    const int Y = area.y + area.height - area.height * i / y_ticks;
    cv::line(img, {area.x - 5, Y}, {area.x + area.width, Y}, cv::Scalar(225, 225, 225));
    cv::putText(
        img, Tick(spec.log_y ? std::pow(10.0, y) : y), {8, Y + 5}, font, 0.45, cv::Scalar(0, 0, 0));
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const int colour = series[k].colour >= 0 ? series[k].colour : static_cast<int>(k);
    const cv::Scalar c = kColours[colour % kNumColours];
    const bool dashed = series[k].dashed;
    std::vector<cv::Point> pts;
    for (size_t i = 0; i < series[k].x.size(); ++i)
      if (std::isfinite(series[k].y[i]) && (!spec.log_y || series[k].y[i] > 0))
        pts.push_back(px(series[k].x[i], series[k].y[i]));
    for (size_t i = 1; i < pts.size(); ++i) DrawSegment(&img, pts[i - 1], pts[i], c, dashed);
    for (const auto& p : pts) cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
    const int ly = top + 20 + 22 * static_cast<int>(k);
    DrawSegment(
        &img, {spec.width - right + 15, ly - 4}, {spec.width - right + 40, ly - 4}, c, dashed);
    cv::putText(
        img, series[k].label, {spec.width - right + 46, ly}, font, 0.45, cv::Scalar(0, 0, 0));
  }
  cv::putText(img, spec.title, {left, 20}, font, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img,
              spec.x_label,
              {area.x + area.width / 2 - 60, spec.height - 20},
              font,
              0.5,
              cv::Scalar(0, 0, 0),
              1,
              cv::LINE_AA);
  cv::putText(img, spec.y_label, {8, top - 8}, font, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  image_proc::WriteImageFile(png, img);
}

}  // namespace povscan::plot
