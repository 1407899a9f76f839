#include "machining/roughing.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "machining/drop_cutter.h"

namespace povscan::machining {

std::string Pocket::Describe(const Tool& tool) const {
  return Str("the ",
             tool.Describe(),
             " does not fit the pocket at x [",
             box.min().x(),
             ", ",
             box.max().x(),
             "] y [",
             box.min().y(),
             ", ",
             box.max().y(),
             "] mm (about ",
             width_mm,
             " mm wide at z = ",
             level_z,
             ", floor at z = ",
             floor_z,
             "): left unmachined");
}

HeightGrid OffsetEnvelope(const HeightGrid& surface,
                          const Tool& tool,
                          double allowance,
                          int threads) {
  Tool grown = tool;
  grown.diameter += 2 * allowance;
  HeightGrid e = DropCutter(surface, grown).Envelope(threads);
  for (float& z : e.z) z += static_cast<float>(allowance);
  return e;
}

std::vector<double> RoughingLevels(double lowest,
                                   double highest,
                                   double stock_top,
                                   double step_down) {
  const double n = (stock_top - lowest) / step_down;
  POVSCAN_THROW_UNLESS(n <= 100000,
                       "roughing.step_down",
                       step_down,
                       " mm makes ",
                       std::ceil(n),
                       " levels for ",
                       stock_top - lowest,
                       " mm of stock; the limit is 100000");
  std::vector<double> levels;
  // The part's highest plateau is faced first when it lies above the first step.
  if (highest < stock_top && highest > stock_top - step_down) levels.push_back(highest);
  for (int k = 1; stock_top - k * step_down > lowest + 1e-6; ++k)
    levels.push_back(stock_top - k * step_down);
  if (lowest < stock_top && (levels.empty() || levels.back() > lowest + 1e-6))
    levels.push_back(lowest);
  return levels;
}

namespace {

// The mask padded by one forbidden cell on every side (the region's edge bounds the rings too).
cv::Mat Padded(const std::vector<uint8_t>& mask, int nx, int ny) {
  cv::Mat m(ny + 2, nx + 2, CV_8U, cv::Scalar(0));
  for (int j = 0; j < ny; ++j)
    std::copy_n(&mask[static_cast<size_t>(j) * nx], nx, m.ptr<uint8_t>(j + 1) + 1);
  return m;
}

}  // namespace

std::vector<Ring> ClearingRings(const std::vector<uint8_t>& allowed,
                                const HeightGrid& grid,
                                double step_over) {
  std::vector<Ring> rings;
  const cv::Mat mask = Padded(allowed, grid.nx, grid.ny);
  if (cv::countNonZero(mask) == 0) return rings;
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double max_dist = 0;
  cv::minMaxLoc(dist, nullptr, &max_dist);
  const double step_cells = step_over / grid.cell;
  for (int k = 0; 1.0 + k * step_cells <= max_dist + 1e-9; ++k) {
    cv::Mat ring_mask = dist >= (1.0 + k * step_cells - 1e-6);
    // Only the part of the image the ring can be in (it shrinks inwards), padded by one cell.
    cv::Rect roi = cv::boundingRect(ring_mask);
    roi = (roi + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, mask.cols, mask.rows);
    std::vector<std::vector<cv::Point>> contours;
    // Every boundary cell is kept: the level's height follows the envelope cell by cell.
    cv::findContours(ring_mask(roi), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE, roi.tl());
    for (const auto& c : contours) {
      Ring ring{k, {}};
      for (const cv::Point& p : c) ring.points.push_back(grid.Centre(p.x - 1, p.y - 1));
      ring.points.push_back(ring.points.front());
      rings.push_back(std::move(ring));
    }
  }
  return rings;
}

std::vector<Pocket> UnreachablePockets(const HeightGrid& surface,
                                       const HeightGrid& envelope,
                                       double allowance,
                                       const std::vector<double>& levels) {
  std::vector<Pocket> pockets;
  const int nx = surface.nx, ny = surface.ny;
  cv::Mat reported(ny, nx, CV_8U, cv::Scalar(0));
  for (double z : levels) {
    cv::Mat open(ny, nx, CV_8U);
    for (size_t k = 0; k < surface.Size(); ++k)
      open.data[k] = surface.z[k] + allowance < z - 1e-6 ? 1 : 0;
    cv::Mat labels;
    const int n = cv::connectedComponents(open, labels, 8, CV_32S);
    std::vector<uint8_t> reached(n, 0), seen(n, 0);
    for (size_t k = 0; k < surface.Size(); ++k) {
      const int l = reinterpret_cast<const int*>(labels.data)[k];
      if (l > 0 && envelope.z[k] <= z) reached[l] = 1;
      if (l > 0 && reported.data[k]) seen[l] = 1;
    }
    cv::Mat dist;
    cv::distanceTransform(open, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    for (int l = 1; l < n; ++l) {
      if (reached[l] || seen[l]) continue;
      Pocket p;
      p.level_z = z;
      p.floor_z = 1e300;
      double max_d = 0;
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          if (labels.at<int>(j, i) != l) continue;
          const Eigen::Vector2d c = surface.Centre(i, j);
          p.box.extend(c);
          p.floor_z = std::min<double>(p.floor_z, surface.At(i, j));
          p.area_mm2 += surface.CellArea();
          max_d = std::max<double>(max_d, dist.at<float>(j, i));
          reported.at<uint8_t>(j, i) = 1;
        }
      // Features under two cells wide are below the map's resolution (and the scan's noise).
      if (max_d < 1.5) continue;
      p.width_mm = (2 * max_d - 1) * surface.cell;
      pockets.push_back(p);
    }
  }
  return pockets;
}

std::vector<Pocket> PocketsTooNarrowFor(const HeightGrid& surface,
                                        const Tool& tool,
                                        double allowance,
                                        double stock_top,
                                        double step_down,
                                        int threads) {
  const HeightGrid e = OffsetEnvelope(surface, tool, allowance, threads);
  const auto [lo, hi] = std::minmax_element(surface.z.begin(), surface.z.end());
  return UnreachablePockets(surface,
                            e,
                            allowance,
                            RoughingLevels(*lo + allowance, *hi + allowance, stock_top, step_down));
}

namespace {

// Cuts every ring of one level at height z, riding up to the envelope where it lies higher;
// approach from `above` (the previous level + 1 mm).
void CutLevel(const std::vector<Ring>& rings,
              const HeightGrid& envelope,
              double z,
              double above,
              const RoughingParams& params,
              int64_t max_moves,
              Toolpath* path) {
  // Innermost rings first: the cutter works outwards from where it plunged.
  for (auto it = rings.rbegin(); it != rings.rend(); ++it) {
    const auto& ring = it->points;
    POVSCAN_THROW_UNLESS(static_cast<int64_t>(path->moves.size() + ring.size() + 4) <= max_moves,
                         "max_path_points",
                         "roughing needs more than ",
                         max_moves,
                         " moves; use a larger step_down, step_over or depth-map cell");
    std::vector<double> zs;
    for (const Eigen::Vector2d& q : ring)
      zs.push_back(
          std::max<double>(z, envelope.At(envelope.ColumnOf(q.x()), envelope.RowOf(q.y()))));
    path->Enter({ring[0].x(), ring[0].y(), zs[0]}, above, params.plunge_rate);
    path->FeedAlong(ring, zs, params.feed_rate);
    path->Retract();
  }
}

}  // namespace

RoughingResult PlanRoughing(const ToolSurface& surface,
                            const RoughingParams& params,
                            double allowance,
                            double stock_top,
                            double safe_z,
                            int64_t max_moves,
                            int threads) {
  const double step_over = params.UsedStepOver();
  POVSCAN_THROW_UNLESS(step_over <= params.tool.Radius() + 1e-9,
                       "roughing.step_over",
                       step_over,
                       " mm is more than the ",
                       params.tool.Describe(),
                       "'s radius: the rings would leave islands uncut");
  RoughingResult r;
  r.path.name = "roughing";
  r.path.tool = params.tool;
  r.path.spindle_speed = params.spindle_speed;
  r.path.safe_z = safe_z;
  const HeightGrid& s = surface.z;
  const HeightGrid e = OffsetEnvelope(s, params.tool, allowance, threads);
  const auto [e_lo, e_hi] = std::minmax_element(e.z.begin(), e.z.end());
  const std::vector<double> levels = RoughingLevels(*e_lo, *e_hi, stock_top, params.step_down);
  // Pockets are looked for down to the part's lowest point, below where the tool can go.
  const auto [s_lo, s_hi] = std::minmax_element(s.z.begin(), s.z.end());
  r.unreachable = UnreachablePockets(
      s,
      e,
      allowance,
      RoughingLevels(*s_lo + allowance, *s_hi + allowance, stock_top, params.step_down));
  r.path.Rapid({s.Centre(0, 0).x(), s.Centre(0, 0).y(), safe_z});
  double above = stock_top + 1;
  std::vector<uint8_t> allowed(s.Size()), last_allowed;
  std::vector<Ring> rings;
  // A level takes in the positions where the envelope lies up to half a step-down above it and
  // rides over them at the envelope's height: a floor measured with noise is cleared whole.
  const double follow = params.step_down / 2;
  for (double z : levels) {
    RoughingLevel level{z, 0, 0};
    for (size_t k = 0; k < s.Size(); ++k) {
      allowed[k] = e.z[k] <= z + follow ? 1 : 0;
      level.allowed_mm2 += allowed[k] * s.CellArea();
    }
    // Walls that stand straight give the same allowed area level after level: its rings once.
    if (allowed != last_allowed) {
      rings = ClearingRings(allowed, s, step_over);
      last_allowed = allowed;
    }
    level.rings = static_cast<int>(rings.size());
    for (const Ring& ring : rings)
      if (ring.k == 0) r.outlines.push_back(ring.points);
    CutLevel(rings, e, z, above, params, max_moves, &r.path);
    r.levels.push_back(level);
    above = z + 1;
  }
  r.path.Retract();
  return r;
}

}  // namespace povscan::machining
