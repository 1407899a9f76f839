#pragma once
// Pictures of height grids (depth maps, residuals) as PNG with OpenCV drawing: a colour map, axes
// in mm, a colour bar with its label as the legend, a title, and optional polylines on top.

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace povscan::pipeline {

/// The colours a map is drawn in.
enum class MapColours {
  kHeight,     ///< Viridis, low to high.
  kDiverging,  ///< Blue (negative) - white (0) - red (positive).
  kGrey,       ///< Grey levels, as the paper's depth image.
};

/// A polyline drawn over the map (XY, mm).
struct MapOverlay {
  std::vector<Eigen::Vector2d> points;
  Eigen::Vector3i bgr{255, 255, 255};
  int thickness{1};
};

/// What to draw.
struct MapPicture {
  std::string title, value_label;  ///< The title, and the colour bar's label (e.g. "z (mm)").
  Eigen::Vector2d origin{0, 0};    ///< The corner of cell (0, 0), mm.
  double cell{1};                  ///< Cell side, mm.
  int nx{0}, ny{0};                ///< Columns along x, rows along y.
  const float* values{nullptr};    ///< nx * ny values, row j = y; NaN drawn grey (no data).
  double v_min{0}, v_max{1};       ///< The colour scale's ends (values beyond are clipped).
  MapColours colours{MapColours::kHeight};
  std::vector<MapOverlay> overlays;
  /// Lines under the colour bar: a text, with a short line in the overlay's colour when given.
  std::vector<std::pair<std::string, std::optional<Eigen::Vector3i>>> legend;
  int max_side_px{900};  ///< The map's longer side on screen.
};

/// Draws the picture and writes it as PNG. Throws Error if the file cannot be written.
void WriteMapPicture(const MapPicture& picture, const std::filesystem::path& png);

}  // namespace povscan::pipeline
