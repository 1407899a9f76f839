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
  kSymmetry,  ///< The centre of point symmetry of the corner's X-junction on the float image
              ///< (RefineCornerBySymmetry).
};
/// Names: none, subpix, symmetry.
const EnumNames<CornerRefinement>& CornerRefinementNames();

/// The centre of point symmetry of the X-junction near `start` in `image` (CV_32FC1): the c that
/// minimises sum_d w(d) (I(c + d) - I(c - d))^2 over offsets |d| <= `radius_px`, by Gauss-Newton
/// on a bicubic interpolant of the image smoothed by a Gaussian of `sigma_px` (Schops et al. 2020,
/// "Why having 10,000 parameters in your camera model is better than twelve", s.4.2, the
/// symmetry cost with a translation only). Two straight edges crossing stay an exact X-junction
/// under any perspective, and symmetric blur keeps it point-symmetric, so the cost's minimum is the
/// corner whatever the view. nullopt if the fit is singular or leaves the window.
std::optional<Eigen::Vector2d> RefineCornerBySymmetry(const cv::Mat& image,
                                                      const Eigen::Vector2d& start,
                                                      double radius_px,
                                                      double sigma_px = 2.0);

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
