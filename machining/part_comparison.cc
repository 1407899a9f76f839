#include "machining/part_comparison.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace povscan::machining {

GougeStats Gouges(const HeightGrid& machined, const HeightGrid& truth, double tolerance_mm) {
  GougeStats g;
  g.tolerance_mm = tolerance_mm;
  for (int j = 0; j < truth.ny; ++j)
    for (int i = 0; i < truth.nx; ++i) {
      const double d = truth.At(i, j) - machined.At(i, j);
      if (d > tolerance_mm) ++g.cells_over;
      if (d > g.max_mm) {
        g.max_mm = d;
        g.at = truth.Centre(i, j);
      }
    }
  return g;
}

ResidualStats Residual(const HeightGrid& machined,
                       const HeightGrid& truth,
                       const std::vector<uint8_t>& mask) {
  ResidualStats r;
  r.max_mm = -1e300;
  double sum = 0, sum2 = 0;
  for (size_t k = 0; k < truth.Size(); ++k) {
    if (!mask.empty() && !mask[k]) continue;
    const double d = machined.z[k] - truth.z[k];
    sum += d;
    sum2 += d * d;
    r.max_mm = std::max(r.max_mm, d);
    ++r.cells;
  }
  if (r.cells == 0) return ResidualStats{};
  r.mean_mm = sum / r.cells;
  r.rms_mm = std::sqrt(sum2 / r.cells);
  return r;
}

ResidualStats CuspHeights(const HeightGrid& machined,
                          const std::vector<uint8_t>& mask,
                          double window_mm) {
  cv::Mat z(machined.ny, machined.nx, CV_32F, const_cast<float*>(machined.z.data()));
  const int n = static_cast<int>(std::ceil(window_mm / machined.cell));
  cv::Mat low;
  cv::erode(z,
            low,
            cv::getStructuringElement(cv::MORPH_RECT, {1, 2 * n + 1}),
            {-1, -1},
            1,
            cv::BORDER_REPLICATE);
  HeightGrid valley = machined;
  std::copy_n(reinterpret_cast<const float*>(low.data), valley.Size(), valley.z.begin());
  return Residual(machined, valley, mask);
}

std::vector<uint8_t> FlatAreas(const HeightGrid& truth, double radius_mm, double tolerance_mm) {
  cv::Mat z(truth.ny, truth.nx, CV_32F, const_cast<float*>(truth.z.data()));
  const int n = static_cast<int>(std::ceil(radius_mm / truth.cell));
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, {2 * n + 1, 2 * n + 1});
  cv::Mat hi, lo;
  // Outside the grid nothing is known: the border never counts as flat.
  cv::dilate(z, hi, kernel, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(1e30));
  cv::erode(z, lo, kernel, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(-1e30));
  std::vector<uint8_t> flat(truth.Size());
  for (size_t k = 0; k < truth.Size(); ++k)
    flat[k] = (reinterpret_cast<const float*>(hi.data)[k] -
               reinterpret_cast<const float*>(lo.data)[k]) <= tolerance_mm;
  return flat;
}

std::vector<uint8_t> SeenMask(const HeightGrid& fine,
                              const HeightGrid& coarse,
                              const std::vector<uint8_t>& coarse_mask) {
  std::vector<uint8_t> seen(fine.Size(), 0);
  for (int j = 0; j < fine.ny; ++j)
    for (int i = 0; i < fine.nx; ++i) {
      const Eigen::Vector2d c = fine.Centre(i, j);
      const int a = coarse.ColumnOf(c.x()), b = coarse.RowOf(c.y());
      if (coarse.Contains(a, b) && coarse_mask[coarse.Index(a, b)]) seen[fine.Index(i, j)] = 1;
    }
  return seen;
}

std::vector<uint8_t> ObservedFootprints(const DepthMap& map, int guard_cells, double radius_mm) {
  const HeightGrid& g = map.height;
  cv::Mat measured(g.ny, g.nx, CV_8U);
  for (size_t k = 0; k < g.Size(); ++k) measured.data[k] = map.Measured(k) ? 1 : 0;
  cv::Mat observed = measured;
  if (guard_cells > 0) {
    const int w = 2 * guard_cells + 1;
    cv::morphologyEx(measured,
                     observed,
                     cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, {w, w}),
                     {-1, -1},
                     1,
                     cv::BORDER_REPLICATE);
  }
  const int n = static_cast<int>(std::ceil(radius_mm / g.cell));
  cv::Mat inside;
  // Beyond the region nothing was observed.
  cv::erode(observed,
            inside,
            cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * n + 1, 2 * n + 1}),
            {-1, -1},
            1,
            cv::BORDER_CONSTANT,
            cv::Scalar(0));
  return std::vector<uint8_t>(inside.data, inside.data + g.Size());
}

std::vector<uint8_t> Both(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  std::vector<uint8_t> c(a.size());
  for (size_t k = 0; k < a.size(); ++k) c[k] = a[k] && b[k];
  return c;
}

std::vector<uint8_t> Within(const HeightGrid& a, const HeightGrid& b, double tolerance_mm) {
  std::vector<uint8_t> w(a.Size());
  for (size_t k = 0; k < a.Size(); ++k) w[k] = std::abs(a.z[k] - b.z[k]) <= tolerance_mm;
  return w;
}

double VolumeAbove(const HeightGrid& machined, const HeightGrid& truth) {
  double v = 0;
  for (size_t k = 0; k < truth.Size(); ++k) v += std::max(0.0f, machined.z[k] - truth.z[k]);
  return v * truth.CellArea();
}

}  // namespace povscan::machining
