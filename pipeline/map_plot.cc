#include "pipeline/map_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::pipeline {

namespace {

std::string Tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

// A "nice" tick step for a span (1, 2 or 5 times a power of ten, about 6 ticks).
double TickStep(double span) {
  const double raw = span / 6;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

cv::Vec3b Colour(MapColours colours, double t) {
  t = std::clamp(t, 0.0, 1.0);
  if (colours == MapColours::kGrey) {
    const auto g = static_cast<uint8_t>(std::lround(255 * t));
    return {g, g, g};
  }
  if (colours == MapColours::kDiverging) {
    // Blue (0) - white (0.5) - red (1), BGR.
    const double u = std::abs(2 * t - 1);
    const auto fade = static_cast<uint8_t>(std::lround(255 * (1 - u)));
    return t < 0.5 ? cv::Vec3b(255, fade, fade) : cv::Vec3b(fade, fade, 255);
  }
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8U), out;
    for (int k = 0; k < 256; ++k) ramp.at<uint8_t>(0, k) = static_cast<uint8_t>(k);
    cv::applyColorMap(ramp, out, cv::COLORMAP_VIRIDIS);
    return out;
  }();
  return lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(255 * t)));
}

}  // namespace

void WriteMapPicture(const MapPicture& pic, const std::filesystem::path& png) {
  POVSCAN_THROW_UNLESS(pic.nx > 0 && pic.ny > 0 && pic.values, png.string(), "empty map");
  const double scale = static_cast<double>(pic.max_side_px) / std::max(pic.nx, pic.ny);
  const int w = std::max(1, static_cast<int>(std::lround(pic.nx * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(pic.ny * scale)));
  const int left = 80, top = 50, bottom = 60, right = 260;
  cv::Mat img(h + top + bottom, w + left + right, CV_8UC3, cv::Scalar(255, 255, 255));
  const double span = pic.v_max > pic.v_min ? pic.v_max - pic.v_min : 1;
  // The map, row 0 of the picture at the highest y.
  for (int r = 0; r < h; ++r) {
    const int j = std::min(pic.ny - 1, static_cast<int>((h - 1 - r) / scale));
    for (int c = 0; c < w; ++c) {
      const int i = std::min(pic.nx - 1, static_cast<int>(c / scale));
      const float v = pic.values[static_cast<size_t>(j) * pic.nx + i];
      img.at<cv::Vec3b>(top + r, left + c) =
          std::isfinite(v) ? Colour(pic.colours, (v - pic.v_min) / span) : cv::Vec3b(150, 150, 150);
    }
  }
  const double x0 = pic.origin.x(), y0 = pic.origin.y();
  const double x1 = x0 + pic.nx * pic.cell, y1 = y0 + pic.ny * pic.cell;
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(left + static_cast<int>(std::lround((p.x() - x0) / (x1 - x0) * w)),
                     top + h - static_cast<int>(std::lround((p.y() - y0) / (y1 - y0) * h)));
  };
  for (const MapOverlay& o : pic.overlays) {
    std::vector<cv::Point> pts;
    for (const auto& p : o.points) pts.push_back(px(p));
    cv::polylines(
        img, pts, false, cv::Scalar(o.bgr[0], o.bgr[1], o.bgr[2]), o.thickness, cv::LINE_AA);
  }
  const cv::Scalar black(0, 0, 0);
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  cv::rectangle(img, {left, top, w, h}, black, 1);
  const double step = TickStep(std::max(x1 - x0, y1 - y0));
  for (double x = std::ceil(x0 / step) * step; x <= x1 + 1e-9; x += step) {
    const int X = px({x, y0}).x;
    cv::line(img, {X, top + h}, {X, top + h + 5}, black);
    cv::putText(img, Tick(x), {X - 12, top + h + 20}, font, 0.4, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / step) * step; y <= y1 + 1e-9; y += step) {
    const int Y = px({x0, y}).y;
    cv::line(img, {left - 5, Y}, {left, Y}, black);
    cv::putText(img, Tick(y), {left - 45, Y + 4}, font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::putText(img, "x (mm)", {left + w / 2 - 25, top + h + 45}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, "y (mm)", {8, top - 12}, font, 0.5, black, 1, cv::LINE_AA);
  cv::putText(img, pic.title, {left, 25}, font, 0.6, black, 1, cv::LINE_AA);
  // The colour bar and its labels: the legend.
  const int bx = left + w + 30, bw = 22, bh = std::min(h, 300);
  for (int r = 0; r < bh; ++r) {
    const cv::Vec3b c = Colour(pic.colours, 1.0 - static_cast<double>(r) / (bh - 1));
    cv::line(img, {bx, top + r}, {bx + bw, top + r}, cv::Scalar(c[0], c[1], c[2]));
  }
  cv::rectangle(img, {bx, top, bw, bh}, black, 1);
  for (int k = 0; k <= 4; ++k) {
    const int Y = top + bh - 1 - (bh - 1) * k / 4;
    cv::line(img, {bx + bw, Y}, {bx + bw + 5, Y}, black);
    cv::putText(img,
                Tick(pic.v_min + span * k / 4),
                {bx + bw + 8, Y + 4},
                font,
                0.4,
                black,
                1,
                cv::LINE_AA);
  }
  cv::putText(img, pic.value_label, {bx, top + bh + 22}, font, 0.45, black, 1, cv::LINE_AA);
  int ly = top + bh + 44;
  cv::rectangle(img, {bx, ly - 10, 12, 12}, cv::Scalar(150, 150, 150), cv::FILLED);
  cv::putText(img, "no data", {bx + 18, ly}, font, 0.4, black, 1, cv::LINE_AA);
  for (const auto& [text, bgr] : pic.legend) {
    ly += 20;
    int tx = bx;
    if (bgr) {
      cv::line(
          img, {bx, ly - 4}, {bx + 14, ly - 4}, cv::Scalar((*bgr)[0], (*bgr)[1], (*bgr)[2]), 2);
      tx += 18;
    }
    cv::putText(img, text, {tx, ly}, font, 0.4, black, 1, cv::LINE_AA);
  }
  image_proc::WriteImageFile(png, img);
}

}  // namespace povscan::pipeline
