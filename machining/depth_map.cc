#include "machining/depth_map.h"

#include <algorithm>
#include <cfloat>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::machining {

namespace fs = std::filesystem;

double DepthMap::HoleArea() const {
  const auto holes = std::count(count.begin(), count.end(), 0u);
  return static_cast<double>(holes) * height.CellArea();
}

DepthMap BuildDepthMap(const cloud::PointCloud& cloud,
                       const Eigen::AlignedBox2d& region,
                       double cell,
                       const std::string& source) {
  POVSCAN_THROW_UNLESS(!cloud.empty(), source, "the scan has no points: nothing to machine");
  DepthMap map;
  map.height = HeightGrid::Over(region, cell, kNoHeight, source);
  map.count.assign(map.height.Size(), 0);
  size_t inside = 0;
  for (const auto& pt : cloud) {
    const Eigen::Vector3d& p = pt.p_W;
    if (!p.allFinite()) continue;
    const int i = map.height.ColumnOf(p.x()), j = map.height.RowOf(p.y());
    if (!map.height.Contains(i, j) || !region.contains(p.head<2>())) continue;
    const size_t k = map.height.Index(i, j);
    float& z = map.height.z[k];
    z = map.count[k]++ == 0 ? static_cast<float>(p.z()) : std::max(z, static_cast<float>(p.z()));
    ++inside;
  }
  POVSCAN_THROW_UNLESS(inside > 0,
                       source,
                       "none of the scan's ",
                       cloud.size(),
                       " points lies in the region [",
                       region.min().transpose(),
                       "] - [",
                       region.max().transpose(),
                       "]");
  return map;
}

namespace {

cv::Mat AsMat(HeightGrid& g) { return cv::Mat(g.ny, g.nx, CV_32F, g.z.data()); }

}  // namespace

ToolSurface MakeToolSurface(const DepthMap& map, int guard_cells, const std::string& source) {
  ToolSurface s;
  s.z = map.height;
  cv::Mat z = AsMat(s.z);
  // Holes become -FLT_MAX so that the dilation takes the measured neighbours only.
  cv::Mat measured(z.size(), CV_8U);
  for (size_t k = 0; k < s.z.Size(); ++k) {
    measured.data[k] = map.Measured(k) ? 1 : 0;
    if (!map.Measured(k)) s.z.z[k] = -FLT_MAX;
  }
  POVSCAN_THROW_UNLESS(
      cv::countNonZero(measured) > 0, source, "the depth map has no measured cell");
  if (guard_cells > 0) {
    const int w = 2 * guard_cells + 1;
    cv::dilate(z,
               z,
               cv::getStructuringElement(cv::MORPH_RECT, {w, w}),
               {-1, -1},
               1,
               cv::BORDER_CONSTANT,
               cv::Scalar(-FLT_MAX));
  }
  cv::Mat hole(z.size(), CV_8U);
  for (size_t k = 0; k < s.z.Size(); ++k) hole.data[k] = s.z.z[k] == -FLT_MAX ? 1 : 0;
  cv::Mat labels;
  const int n = cv::connectedComponents(hole, labels, 8, CV_32S);
  s.hole_components = n - 1;
  std::vector<float> border(n, -FLT_MAX);
  const int nx = s.z.nx, ny = s.z.ny;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int l = labels.at<int>(j, i);
      if (l == 0) continue;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (!s.z.Contains(i + di, j + dj) || labels.at<int>(j + dj, i + di) != 0) continue;
          border[l] = std::max(border[l], s.z.At(i + di, j + dj));
        }
    }
  s.hole.assign(s.z.Size(), 0);
  for (size_t k = 0; k < s.z.Size(); ++k) {
    const int l = reinterpret_cast<const int*>(labels.data)[k];
    if (l == 0) continue;
    s.hole[k] = 1;
    s.z.z[k] = border[l];
    s.hole_area_mm2 += s.z.CellArea();
  }
  return s;
}

TrueDepth CastTrueDepth(
    const RayCaster& truth, const HeightGrid& like, int samples, double floor_z, double margin_mm) {
  TrueDepth t;
  t.max = like;
  t.min = like;
  const double top = 1e6;
  const Eigen::Vector3d down(0, 0, -1);
  ParallelRows(like.ny, 0, [&](int j) {
    for (int i = 0; i < like.nx; ++i) {
      double hi = -1e300, lo = 1e300;
      for (int b = 0; b < samples; ++b)
        for (int a = 0; a < samples; ++a) {
          // Without a margin: inside the cell, as the points of a scan fall in it; with one: edge
          // to edge of the grown cell.
          const bool edges = margin_mm > 0 && samples > 1;
          const double fx = edges ? static_cast<double>(a) / (samples - 1) : (a + 0.5) / samples;
          const double fy = edges ? static_cast<double>(b) / (samples - 1) : (b + 0.5) / samples;
          const double span = like.cell + 2 * margin_mm;
          const Eigen::Vector2d p = like.origin + like.cell * Eigen::Vector2d(i, j) +
                                    Eigen::Vector2d(-margin_mm + fx * span, -margin_mm + fy * span);
          const auto hit = truth.Cast({p.x(), p.y(), top}, down);
          const double z = hit ? hit->p_W.z() : floor_z;
          hi = std::max(hi, std::max(z, floor_z));
          lo = std::min(lo, std::max(z, floor_z));
        }
      t.max.At(i, j) = static_cast<float>(hi);
      t.min.At(i, j) = static_cast<float>(lo);
    }
  });
  return t;
}

DepthComparison CompareDepth(const DepthMap& scan,
                             const RayCaster& truth,
                             double floor_z,
                             double step_mm,
                             double margin_mm) {
  DepthComparison c;
  c.step_mm = step_mm;
  c.margin_mm = margin_mm;
  c.hole_area_mm2 = scan.HoleArea();
  const TrueDepth inside = CastTrueDepth(truth, scan.height, 3, floor_z);
  const TrueDepth around = CastTrueDepth(truth, scan.height, 3, floor_z, margin_mm);
  double sum = 0, sum2 = 0;
  for (size_t k = 0; k < scan.height.Size(); ++k) {
    if (!scan.Measured(k)) continue;
    const double d = scan.height.z[k] - inside.max.z[k];
    if (around.max.z[k] - around.min.z[k] > step_mm) {
      ++c.step_cells;
      c.step_max_abs_mm = std::max(c.step_max_abs_mm, std::abs(d));
      continue;
    }
    sum += d;
    sum2 += d * d;
    c.max_abs_mm = std::max(c.max_abs_mm, std::abs(d));
    ++c.cells_compared;
  }
  if (c.cells_compared > 0) {
    c.mean_mm = sum / c.cells_compared;
    c.rms_mm = std::sqrt(sum2 / c.cells_compared);
  }
  return c;
}

namespace {

struct GreyScale {
  double z_min{0}, z_max{1};
};

GreyScale ScaleOf(const HeightGrid& g) {
  GreyScale s{1e300, -1e300};
  for (float z : g.z)
    if (std::isfinite(z))
      s.z_min = std::min<double>(s.z_min, z), s.z_max = std::max<double>(s.z_max, z);
  if (s.z_min > s.z_max) s = {0, 1};
  if (s.z_max == s.z_min) s.z_max = s.z_min + 1;
  return s;
}

// The map's scale and origin, kept in the image's description (TIFF and PNG both keep it).
std::string Description(const HeightGrid& g, const GreyScale& s) {
  return Str("povscan depth map: origin_x=",
             g.origin.x(),
             " origin_y=",
             g.origin.y(),
             " cell_mm=",
             g.cell,
             " z_min_mm=",
             s.z_min,
             " z_max_mm=",
             s.z_max,
             " (row 0 is the highest y)");
}

}  // namespace

void WriteDepthMap(const DepthMap& map, const fs::path& dir) {
  fs::create_directories(dir);
  const HeightGrid& g = map.height;
  const GreyScale s = ScaleOf(g);
  // Image row 0 is the highest y, so that the picture shows the part as seen from above.
  cv::Mat f(g.ny, g.nx, CV_32FC1), grey(g.ny, g.nx, CV_16UC1);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      const size_t k = g.Index(i, j);
      const int r = g.ny - 1 - j;
      const float z = g.z[k];
      f.at<float>(r, i) = map.Measured(k) ? z : std::numeric_limits<float>::quiet_NaN();
      grey.at<uint16_t>(r, i) =
          map.Measured(k)
              ? static_cast<uint16_t>(1 + std::lround((z - s.z_min) / (s.z_max - s.z_min) * 65534))
              : 0;
    }
  image_proc::WriteDescribedImage(dir / "depth.tif", f, Description(g, s));
  image_proc::WriteDescribedImage(dir / "depth.png", grey, Description(g, s));
  std::ofstream y(dir / "depth.yaml");
  y.precision(10);
  y << "# povscan depth map: heights (mm, world frame, z up) of the scan's highest point per "
       "cell.\n"
    << "# depth.tif: float heights, NaN = no point measured. depth.png: 16-bit grey levels,\n"
    << "# 0 = no point, g in 1..65535 -> z = z_min + (g - 1) / 65534 * (z_max - z_min).\n"
    << "# Image row 0 is the highest y; cell (column i, row r) has its centre at\n"
    << "# x = origin_x + (i + 0.5) * cell, y = origin_y + (rows - r - 0.5) * cell.\n"
    << "origin_x: " << g.origin.x() << "\norigin_y: " << g.origin.y() << "\ncell_mm: " << g.cell
    << "\ncolumns: " << g.nx << "\nrows: " << g.ny << "\nz_min_mm: " << s.z_min
    << "\nz_max_mm: " << s.z_max
    << "\nhole_cells: " << std::count(map.count.begin(), map.count.end(), 0u)
    << "\nhole_area_mm2: " << map.HoleArea() << "\n";
  POVSCAN_THROW_UNLESS(y.good(), (dir / "depth.yaml").string(), "cannot write");
}

namespace {

// The value of `key=` in a depth map's ImageDescription (TIFF and PNG both keep it).
double DescribedValue(const std::string& desc, const std::string& key, const fs::path& file) {
  const size_t at = desc.find(key + "=");
  double v = 0;
  POVSCAN_THROW_UNLESS(
      at != std::string::npos &&
          ParseNumber(desc.substr(at + key.size() + 1, desc.find(' ', at) - at - key.size() - 1),
                      &v),
      file.string(),
      "not a povscan depth map: its description has no ",
      key);
  return v;
}

}  // namespace

HeightGrid ReadDepthTiff(const fs::path& file) {
  std::string desc;
  const cv::Mat f = image_proc::ReadDescribedImage(file, &desc);
  HeightGrid g = HeightGrid::Make(
      {DescribedValue(desc, "origin_x", file), DescribedValue(desc, "origin_y", file)},
      DescribedValue(desc, "cell_mm", file),
      f.cols,
      f.rows,
      kNoHeight,
      file.string());
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) g.At(i, j) = f.at<float>(g.ny - 1 - j, i);
  return g;
}

}  // namespace povscan::machining
