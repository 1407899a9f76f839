#pragma once
// Line plots written as PNG with OpenCV drawing: enough for povscan's studies, no plotting library.

#include <filesystem>
#include <string>
#include <vector>

namespace povscan::plot {

/// One curve.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  int colour{-1};      ///< Index into the palette (it repeats); -1: the series' own index.
  bool dashed{false};  ///< Dashed line (e.g. one of a pair of variants in the same colour).
};

/// Axes and size.
struct PlotSpec {
  std::string title, x_label, y_label;
  bool log_y{false};  ///< Logarithmic y axis (non-positive values are dropped).
  int width{900}, height{560};
};

/// Draws the series as lines with markers, with axes, ticks, labels and a legend, and writes PNG.
/// Throws Error if the file cannot be written.
void WriteLinePlot(const std::vector<PlotSeries>& series,
                   const PlotSpec& spec,
                   const std::filesystem::path& png);

}  // namespace povscan::plot
