#pragma once
// Finding a calibration target's features in an image, in the order of
// CalibrationTarget::Features_T whatever the view: OpenCV's detectors (findChessboardCornersSB,
// findCirclesGrid) return a grid whose starting corner and direction depend on the view.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "core/calibration_target.h"
#include "core/yaml_reader.h"

namespace povscan::calib {

/// What refines a chessboard's corners after findChessboardCornersSB.
enum class CornerRefinement {
  kNone,      ///< findChessboardCornersSB's own (accuracy flag) on the 8-bit image it is given.
  kSubPix,    ///< cv::cornerSubPix (Forstner and Gulch 1987) on the float image, window from the
              ///< corner spacing.
  kSymmetry,  ///< RefineCornerBySymmetry on the float image, under the board's shading. Corners
              ///< within about 12 px of the image's edge, and all of a board whose corners lie
              ///< under 6.25 px apart, stay as found.
};
/// Names: none, subpix, symmetry.
const EnumNames<CornerRefinement>& CornerRefinementNames();

/// A corner refined by RefineCornerBySymmetry and the shading of its window.
struct SymmetricCorner {
  Eigen::Vector2d corner;   ///< The centre of point symmetry, px.
  Eigen::Vector2d shading;  ///< b: the window lit as 1 + b.(p - corner), relative, per px.
};

/// The corner near `start` in `image` (CV_32FC1) as the X-junction's centre of point symmetry:
/// Schops et al. 2020's symmetry cost (s.4.2), translation only, under a linear shading b fitted
/// with it, or held at `shading` if given (DetectTarget holds the board's; fitted per corner it
/// was measured worse, docs/calibration.md). nullopt for a flat patch, a single edge, no
/// convergence, a shading above 0.5 / radius, or a window not in the image.
std::optional<SymmetricCorner> RefineCornerBySymmetry(
    const cv::Mat& image,
    const Eigen::Vector2d& start,
    double radius_px,
    double sigma_px = 2.0,
    const std::optional<Eigen::Vector2d>& shading = std::nullopt);

/// The features of `target` in `image` (CV_32FC1, 1 = full scale), subpixel, in Features_T order;
/// nullopt if the target is not found whole. The grid's orientation is resolved from the view:
/// of the four ways to walk it, the ones seen from behind (mirrored) are dropped, and of the two
/// left a half turn apart the chessboard's square colours (cols + rows odd) or the circle grid's
/// small first disc pick one.
std::optional<std::vector<Eigen::Vector2d>> DetectTarget(
    const cv::Mat& image,
    const CalibrationTarget& target,
    CornerRefinement refinement = CornerRefinement::kNone);

}  // namespace povscan::calib
