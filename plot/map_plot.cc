#include "plot/map_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::plot {

namespace {

constexpr auto kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(120, 120, 120);

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

std::string Label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", std::abs(v) < 1e-9 ? 0.0 : v);
  return buf;
}

void Text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45) {
  cv::putText(img, s, at, kFont, scale, kBlack, 1, cv::LINE_AA);
}

int TextWidth(const std::string& s, double scale = 0.45) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, 1, &base).width;
}

// The map's placement on the image: its area and the scale from mm to pixels.
struct Frame {
  cv::Rect area;
  double ppm{1};
  double x_min{0}, y_max{0};
  int X(double x) const { return area.x + static_cast<int>(std::floor((x - x_min) * ppm)); }
  int Y(double y) const { return area.y + static_cast<int>(std::floor((y_max - y) * ppm)); }
};

void DrawCells(
    cv::Mat& img, const Frame& f, const GridMap& m, const MapSpec& spec, double lo, double hi) {
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i) {
      const float v = m.values[static_cast<size_t>(i) + static_cast<size_t>(m.nx) * j];
      cv::Scalar c(255, 255, 255);
      if (std::isnan(v)) {
        if (!spec.empty) continue;
        c = Bgr(spec.empty->colour);
      } else if (!spec.categories.empty()) {
        const int k = static_cast<int>(v);
        if (k < 0 || k >= static_cast<int>(spec.categories.size())) continue;
        c = Bgr(spec.categories[k].colour);
      } else {
        c = Bgr(ScaleColour(spec.colours, hi > lo ? (v - lo) / (hi - lo) : 0.5));
      }
      const double x0 = m.x_min + i * m.cell_x, y0 = m.y_min + j * m.cell_y;
      const cv::Point a(f.X(x0), f.Y(y0 + m.cell_y));
      const cv::Point b(std::max(a.x + 1, f.X(x0 + m.cell_x)), std::max(a.y + 1, f.Y(y0)));
      cv::rectangle(img, cv::Rect(a, b), c, cv::FILLED);
    }
}

void DrawAxes(cv::Mat& img, const Frame& f, const GridMap& m, const MapSpec& spec) {
  const cv::Rect& r = f.area;
  cv::rectangle(img, r, kBlack, 1);
  const double x_max = m.x_min + m.nx * m.cell_x;
  // About one tick per 90 px along x and per 45 px along y, at least two.
  for (double x : NiceTicks(m.x_min, x_max, std::max(2, r.width / 90))) {
    const int X = std::clamp(f.X(x), r.x, r.x + r.width);
    cv::line(img, {X, r.y + r.height}, {X, r.y + r.height + 5}, kBlack);
    const std::string s = Label(x);
    Text(img, s, {X - TextWidth(s) / 2, r.y + r.height + 20});
  }
  for (double y : NiceTicks(m.y_min, f.y_max, std::max(1, r.height / 45))) {
    const int Y = std::clamp(f.Y(y), r.y, r.y + r.height);
    cv::line(img, {r.x - 5, Y}, {r.x, Y}, kBlack);
    const std::string s = Label(y);
    Text(img, s, {r.x - 9 - TextWidth(s), Y + 5});
  }
  Text(img,
       spec.x_label,
       {r.x + r.width / 2 - TextWidth(spec.x_label, 0.5) / 2, r.y + r.height + 45},
       0.5);
  Text(img, spec.y_label, {std::max(4, r.x - 60), r.y - 10}, 0.5);
  cv::putText(img, spec.title, {8, 24}, kFont, 0.6, kBlack, 1, cv::LINE_AA);
}

void DrawLegend(cv::Mat& img, int x, int y, const GridMap& m, const MapSpec& spec) {
  std::vector<size_t> count(spec.categories.size(), 0);
  size_t empty = 0;
  for (float v : m.values) {
    if (std::isnan(v)) {
      ++empty;
      continue;
    }
    const int k = static_cast<int>(v);
    if (k >= 0 && k < static_cast<int>(count.size())) ++count[k];
  }
  auto item = [&](const MapCategory& c, size_t n) {
    cv::rectangle(img, cv::Rect(x, y - 12, 16, 16), Bgr(c.colour), cv::FILLED);
    cv::rectangle(img, cv::Rect(x, y - 12, 16, 16), kGrey, 1);
    Text(img, c.label + " (" + std::to_string(n) + ")", {x + 24, y + 1});
    y += 24;
  };
  for (size_t k = 0; k < spec.categories.size(); ++k) item(spec.categories[k], count[k]);
  if (spec.empty) item(*spec.empty, empty);
}

void DrawColourBar(
    cv::Mat& img, int x, int y, int height, double lo, double hi, const MapSpec& spec) {
  Text(img, spec.scale_label, {x, y - 10}, 0.5);
  for (int p = 0; p < height; ++p)
    cv::line(img,
             {x, y + p},
             {x + 18, y + p},
             Bgr(ScaleColour(spec.colours, 1.0 - double(p) / (height - 1))));
  cv::rectangle(img, cv::Rect(x, y, 19, height), kGrey, 1);
  const double span = hi > lo ? hi - lo : 1;
  for (double t : NiceTicks(lo, hi, 5)) {
    if (t < lo - 1e-9 || t > hi + 1e-9) continue;
    const int Y = y + static_cast<int>(std::round((hi - t) / span * (height - 1)));
    cv::line(img, {x + 19, Y}, {x + 24, Y}, kBlack);
    Text(img, Label(t), {x + 28, Y + 5});
  }
}

void DrawOverlays(cv::Mat& img, const Frame& f, const MapSpec& spec) {
  cv::Mat area = img(f.area);
  for (const MapOverlay& o : spec.overlays) {
    std::vector<cv::Point> pts;
    for (const auto& [x, y] : o.points) pts.emplace_back(f.X(x) - f.area.x, f.Y(y) - f.area.y);
    cv::polylines(area, pts, false, Bgr(o.colour), o.thickness, cv::LINE_AA);
  }
}

void DrawNotes(cv::Mat& img, int x, int y, const MapSpec& spec) {
  for (const MapNote& n : spec.notes) {
    int tx = x;
    if (n.colour) {
      cv::line(img, {x, y - 4}, {x + 16, y - 4}, Bgr(*n.colour), 2);
      tx += 24;
    }
    Text(img, n.text, {tx, y});
    y += 22;
  }
}

}  // namespace

Rgb ScaleColour(MapColours colours, double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  if (colours == MapColours::kGrey) {
    const auto g = static_cast<uint8_t>(std::lround(255 * t));
    return {g, g, g};
  }
  if (colours == MapColours::kDiverging) {
    const auto fade = static_cast<uint8_t>(std::lround(255 * (1 - std::abs(2 * t - 1))));
    return t < 0.5 ? Rgb{fade, fade, 255} : Rgb{255, fade, fade};
  }
  return Viridis(t);
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(t);
  return ticks;
}

Rgb Viridis(double t) {
  static const Rgb kStops[] = {{68, 1, 84},
                               {71, 44, 122},
                               {59, 81, 139},
                               {44, 113, 142},
                               {33, 144, 141},
                               {39, 173, 129},
                               {92, 200, 99},
                               {170, 220, 50},
                               {253, 231, 37}};
  constexpr int n = sizeof(kStops) / sizeof(kStops[0]);
  const double s = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (n - 1);
  const int k = std::min(n - 2, static_cast<int>(s));
  const double u = s - k;
  auto mix = [&](uint8_t a, uint8_t b) {
    return static_cast<uint8_t>(std::lround(a + u * (b - a)));
  };
  return {mix(kStops[k].r, kStops[k + 1].r),
          mix(kStops[k].g, kStops[k + 1].g),
          mix(kStops[k].b, kStops[k + 1].b)};
}

std::vector<uint8_t> EncodeMapPlot(const GridMap& m, const MapSpec& spec) {
  POVSCAN_THROW_UNLESS(m.nx > 0 && m.ny > 0 && m.cell_x > 0 && m.cell_y > 0,
                       spec.title,
                       "map plot: empty grid (",
                       m.nx,
                       " x ",
                       m.ny,
                       " cells)");
  POVSCAN_THROW_UNLESS(m.values.size() == static_cast<size_t>(m.nx) * m.ny,
                       spec.title,
                       "map plot: ",
                       m.values.size(),
                       " values for ",
                       m.nx,
                       " x ",
                       m.ny,
                       " cells");
  double lo = 1e300, hi = -1e300;
  for (float v : m.values)
    if (std::isfinite(v)) lo = std::min<double>(lo, v), hi = std::max<double>(hi, v);
  if (lo > hi) lo = 0, hi = 1;
  if (spec.range) std::tie(lo, hi) = *spec.range;
  const double w_mm = m.nx * m.cell_x, h_mm = m.ny * m.cell_y;
  Frame f;
  f.ppm = std::min(spec.max_width / w_mm, spec.max_height / h_mm);
  f.x_min = m.x_min;
  f.y_max = m.y_min + h_mm;
  const int left = 80, top = 60, bottom = 70, legend_w = 260;
  const int w = std::max(1, static_cast<int>(std::round(w_mm * f.ppm)));
  const int h = std::max(1, static_cast<int>(std::round(h_mm * f.ppm)));
  f.area = cv::Rect(left, top, w, h);
  const int n_items = static_cast<int>(spec.categories.size()) + (spec.empty ? 1 : 0);
  const int n_notes = static_cast<int>(spec.notes.size());
  const int legend_h = (spec.categories.empty() ? 240 + 24 * n_items : 24 * n_items) + 22 * n_notes;
  const int width = std::max(left + w + 30 + legend_w, TextWidth(spec.title, 0.6) + 20);
  const int height = std::max(top + h + bottom, top + legend_h + 30);
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawCells(img, f, m, spec, lo, hi);
  DrawOverlays(img, f, spec);
  DrawAxes(img, f, m, spec);
  const int lx = left + w + 30;
  int notes_y = top + 12 + 24 * n_items;
  if (spec.categories.empty()) {
    DrawColourBar(img, lx, top + 20, 200, lo, hi, spec);
    notes_y = top + 270 + 24 * (spec.empty ? 1 : 0);
    if (spec.empty) {
      MapSpec only_empty;
      only_empty.empty = spec.empty;
      DrawLegend(img, lx, top + 270, m, only_empty);
    }
  } else {
    DrawLegend(img, lx, top + 12, m, spec);
  }
  DrawNotes(img, lx, notes_y, spec);
  return image_proc::EncodeImage(".png", img, spec.title);
}

void WriteMapPlot(const GridMap& map, const MapSpec& spec, const std::filesystem::path& png) {
  const std::vector<uint8_t> bytes = EncodeMapPlot(map, spec);
  std::FILE* f = std::fopen(png.string().c_str(), "wb");
  POVSCAN_THROW_UNLESS(f, png.string(), "cannot write plot");
  const size_t n = std::fwrite(bytes.data(), 1, bytes.size(), f);
  const bool ok = std::fclose(f) == 0 && n == bytes.size();
  POVSCAN_THROW_UNLESS(ok, png.string(), "cannot write plot (disk full?)");
}

}  // namespace povscan::plot
