#pragma once
// Laser-stripe extraction: one subpixel stripe position per sensor column.
// Images are single-channel float, linear irradiance, 1.0 = full scale. The stripe runs along the
// sensor columns' direction (along the laser line); each column u is one "sensor line" across the
// stripe and yields the row coordinate v of the stripe centre (OpenCV convention: the centre of
// row 0 is v = 0).

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/yaml_reader.h"

namespace povscan::image_proc {

/// The stripe in one sensor column.
struct StripeSample {
  double v{0};        ///< Subpixel row of the stripe centre.
  bool valid{false};  ///< False when no stripe was found in this column.
  double peak{0};     ///< Peak intensity (full scale = 1).
  double quality{0};  ///< 0..1: the peak intensity relative to full scale.
};

/// One StripeSample per sensor column.
using StripeProfile = std::vector<StripeSample>;

/// The extraction methods, with the papers they follow.
enum class ExtractorMethod {
  /// The brightest pixel, no subpixel step: the baseline.
  kPeak,
  /// Thresholded centre of gravity in a window around the peak (e.g. Fisher & Naidu, "A
  /// comparison of algorithms for subpixel peak detection", 1996).
  kCentreOfGravity,
  /// Vertex of the parabola through the peak sample and its two neighbours (Fisher & Naidu 1996).
  kParabola,
  /// Three-point Gaussian: the parabola through the logarithms of the three samples, exact for a
  /// Gaussian profile (Fisher & Naidu 1996; Naidu & Fisher, BMVC 1991).
  kGaussian3,
  /// Zero crossing of the fourth-order FIR derivative g(i) = x(i-2) + x(i-1) - x(i+1) - x(i+2)
  /// (Blais & Rioux, "Real-time numerical peak detector", Signal Processing 11, 1986).
  kBlaisRioux,
  /// Steger's curvilinear detector: the Hessian of the Gaussian-smoothed image gives the line's
  /// normal n (eigenvector of the largest |eigenvalue|) and the offset t = -(g . n) / (n' H n)
  /// along it (Steger, "An unbiased detector of curvilinear structures", IEEE TPAMI 20(2), 1998).
  kSteger,
  /// Midpoint of the two subpixel edges (O'Gorman-style, area sampling; O'Gorman, IEEE TPAMI
  /// 18(7), 1996).
  kOGorman,
  /// A stripe extractor of the user's, in a shared library behind the C ABI of
  /// image_proc/povscan_extractor_abi.h, run in a host process (docs/plugins.md).
  kPlugin,
};

/// Every built-in method, in the order above (not kPlugin).
const std::vector<ExtractorMethod>& AllMethods();

/// Parameters shared by the extractors. Defaults suit the default probe's noise-free renders.
struct ExtractorParams {
  ExtractorMethod method{ExtractorMethod::kGaussian3};  ///< Which algorithm.
  double min_peak{0.02};   ///< A column whose peak is below this (full scale 1) has no stripe.
  double background{0.0};  ///< Dark level subtracted before fitting (1 = full scale); "auto" (-1):
                           ///< the median of 15 samples spread over the window, per sensor column.
  int window_px{8};        ///< Half-width, in rows, of the window around the peak.
  double cog_threshold{0.1};  ///< Centre of gravity: fraction of the peak subtracted as threshold.
  double edge_level{0.5};     ///< O'Gorman: edge level as a fraction of the peak (0.5 = FWHM).
  /// A stripe cut off by an occlusion or shadow edge right next to its peak is refused: both
  /// neighbours of the peak pixel must reach this fraction of the peak (above background).
  double min_flank_ratio{0.05};
  double steger_sigma_px{1.2};  ///< Steger: sigma of the Gaussian derivative kernels, px.
  std::string plugin;           ///< kPlugin: the plug-in library, an absolute path.
  /// kPlugin: the longest a plug-in may take for one image before its host process is killed.
  double plugin_timeout_s{60};
};

/// An extractor as the user names it: a built-in method, or kPlugin and its library.
struct ExtractorChoice {
  ExtractorMethod method{ExtractorMethod::kGaussian3};  ///< Which algorithm.
  std::string plugin;  ///< kPlugin: the library, an absolute path; else empty.
};

/// The methods' YAML/CLI names: peak, cog, parabola, gaussian, blais_rioux, steger, ogorman, and
/// plugin (which needs a library: `plugin:PATH.so`).
const EnumNames<ExtractorMethod>& MethodNames();
/// The method's YAML/CLI name.
std::string MethodName(ExtractorMethod method);
/// Parses a method name; throws Error(source, ...) listing the valid names.
ExtractorMethod ParseMethod(const std::string& name, const std::string& source);
/// Parses `NAME` or `plugin:PATH` (PATH relative to `base_dir`). A plug-in is loaded and its ABI
/// checked at once (LoadPlugin), so a bad one is refused before anything renders.
ExtractorChoice ParseExtractor(const std::string& text,
                               const std::string& source,
                               const std::filesystem::path& base_dir = {});
/// The name reports give an extractor: the method's name, or `plugin:STEM` for a plug-in
/// (STEM: the library's file name without a leading "lib" and its extensions).
std::string ExtractorName(ExtractorMethod method, const std::string& plugin);
/// ExtractorName of the choice.
std::string ExtractorName(const ExtractorChoice& choice);
/// Loads `extractor:` parameters from YAML (unknown keys are errors). `plugin: PATH` (relative to
/// the file) selects a plug-in; `method` may then be omitted or must be `plugin`.
ExtractorParams LoadExtractorParams(const YamlNode& node);

/// Finds the stripe in one line of `n` samples (stride 1) within rows [first, last].
StripeSample ExtractLine(const float* line, int n, int first, int last, const ExtractorParams& p);

/// Finds the stripe in every column of `image` (CV_32FC1) within rows [first_row, last_row].
/// Steger uses the 2D neighbourhood of each column's peak; the others work column by column; a
/// plug-in gets the band of rows (image_proc/extractor_plugin.h). `image_name` names the image in
/// a plug-in's errors.
StripeProfile ExtractStripe(const cv::Mat& image,
                            const ExtractorParams& params,
                            int first_row = 0,
                            int last_row = -1,
                            const std::string& image_name = "");

/// Converts an 8- or 16-bit single-channel image to CV_32FC1 with 1.0 = full scale.
cv::Mat ToFloatImage(const cv::Mat& image);

}  // namespace povscan::image_proc
