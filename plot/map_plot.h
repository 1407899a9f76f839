#pragma once
// Maps of values on a regular x-y grid (top views in mm: coverage, height maps) drawn as PNG with
// what a reader expects of a figure: a title, axes with ticks in mm at an equal scale on both,
// and a legend (one swatch per category with its count and share) or a colour bar (continuous
// values, with their unit).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace povscan::plot {

/// An 8-bit colour.
struct Rgb {
  uint8_t r{0}, g{0}, b{0};
};

/// Values on a grid of nx x ny cells; cell (i, j) spans [x_min + i * cell_x, ... + cell_x] and
/// the same along y. NaN marks a cell without a value (drawn in the `empty` colour).
struct GridMap {
  double x_min{0}, y_min{0};    ///< Corner of cell (0, 0), mm.
  double cell_x{1}, cell_y{1};  ///< Cell size, mm.
  int nx{0}, ny{0};             ///< Cells along x and y.
  std::vector<float> values;    ///< nx * ny, index i + nx * j.
  /// The value of cell (i, j).
  float& at(int i, int j) { return values[static_cast<size_t>(i) + static_cast<size_t>(nx) * j]; }
};

/// One category of a categorical map: cells whose value is its index in MapSpec::categories.
struct MapCategory {
  std::string label;  ///< Legend text ("covered").
  Rgb colour;         ///< Its swatch.
};

/// The colour scale of a continuous map.
enum class MapColours {
  kViridis,    ///< Low to high (heights, errors).
  kDiverging,  ///< Blue (low) - white (middle) - red (high), for signed differences.
  kGrey,       ///< Black to white: the paper's grey-level depth image.
};

/// A polyline drawn over the map (toolpaths, contours), in mm.
struct MapOverlay {
  std::vector<std::pair<double, double>> points;  ///< (x, y) mm.
  Rgb colour;                                     ///< Its colour.
  int thickness{1};                               ///< Line width, px.
};

/// A line of text in the legend, with a short line in `colour` before it when set.
struct MapNote {
  std::string text;           ///< The text.
  std::optional<Rgb> colour;  ///< The overlay it explains, if any.
};

/// How a map is drawn.
struct MapSpec {
  std::string title;  ///< Above the map.
  std::string x_label{"x (mm)"}, y_label{"y (mm)"};
  /// Categorical map: each value is an index into these; the legend gives each one's count and
  /// share of the non-empty cells. Empty: a continuous map with a colour bar.
  std::vector<MapCategory> categories;
  std::string scale_label;           ///< Continuous maps: the colour bar's label ("z (mm)").
  std::optional<MapCategory> empty;  ///< Cells without a value; in the legend when set.
  MapColours colours{MapColours::kViridis};  ///< Continuous maps: the colour scale.
  /// Continuous maps: the colour scale's ends (values beyond are clipped); unset: the values'
  /// range.
  std::optional<std::pair<double, double>> range;
  std::vector<MapOverlay> overlays;     ///< Drawn over the cells, clipped to the map.
  std::vector<MapNote> notes;           ///< Legend lines after the colour bar or the categories.
  int max_width{760}, max_height{600};  ///< Size of the map area at most, px.
};

/// Draws `map` with its title, axes, legend or colour bar; returns the PNG bytes. Throws Error for
/// an empty grid or values that do not match it.
std::vector<uint8_t> EncodeMapPlot(const GridMap& map, const MapSpec& spec);

/// EncodeMapPlot written to `png`. Throws Error if the file cannot be written.
void WriteMapPlot(const GridMap& map, const MapSpec& spec, const std::filesystem::path& png);

/// Ticks at 1, 2 or 5 x 10^k spacing covering [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target = 6);

/// The viridis colour map at t in [0, 1] (clamped).
Rgb Viridis(double t);

/// The colour of `colours` at t in [0, 1] (clamped).
Rgb ScaleColour(MapColours colours, double t);

}  // namespace povscan::plot
