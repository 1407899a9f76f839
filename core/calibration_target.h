#pragma once
// Calibration targets as exact geometry: a chessboard plate and a circle-grid plate. The target
// frame T: origin at the first feature (inner corner or circle centre), x along the first row, y
// along the columns, z out of the printed face; the face lies in z_T = 0 and the plate behind it.
// Feature order is OpenCV's (row by row, cols per row), as findChessboardCornersSB and
// findCirclesGrid return them once their orientation is resolved (calib/ DetectTarget).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan {

/// Which pattern a plate carries.
enum class TargetPattern {
  kChessboard,  ///< Squares; features are the inner corners.
  kCircleGrid,  ///< Dark discs on a light plate in a symmetric grid; features are the centres.
};

/// A flat calibration plate.
struct CalibrationTarget {
  TargetPattern pattern{TargetPattern::kChessboard};
  int cols{11};                  ///< Features per row (inner corners, or circles).
  int rows{8};                   ///< Rows of features. A chessboard needs cols + rows odd.
  double pitch_mm{4};            ///< Square size, or circle spacing.
  double circle_diameter_mm{2};  ///< Circle grid: disc diameter.
  double margin_mm{4};           ///< Plain border around the pattern (past the outer squares).
  double thickness_mm{3};        ///< Plate thickness.
  double light_albedo{0.8};      ///< Reflectance of the light squares / the plate.
  double dark_albedo{0.05};      ///< Reflectance of the dark squares / discs.
  RigidTransform X_WT{RigidTransform::Identity()};  ///< The target frame in the world.

  /// The features in T, OpenCV order.
  std::vector<Eigen::Vector3d> Features_T() const;
  /// The plate's extent in T: min and max corners (z from -thickness to 0).
  std::array<Eigen::Vector3d, 2> PlateBox_T() const;
  /// A short name for reports: "chessboard 11x8, 4 mm" or "circle grid ...".
  std::string Describe() const;
};

/// The largest side a calibration target may have (mm). A larger plate is no target for a laser
/// probe's field of view; the bound keeps every vertex, view and scan over a target finite.
constexpr double kMaxTargetSideMm = 2000;
/// The range of a target's lengths: (0, kMaxTargetSideMm].
inline NumberRange TargetLength() { return {0, kMaxTargetSideMm, false, true}; }

/// Throws Error at `node` (a target block) unless each of the target's `corners_W` lies in the
/// modelled world (core/scene.h), naming `pose`'s place when the file gave one.
void CheckTargetInWorld(const YamlNode& node,
                        const std::vector<Eigen::Vector3d>& corners_W,
                        const std::optional<YamlNode>& pose);

/// Loads a `target:` block: { pattern: chessboard | circle_grid, cols, rows, pitch_mm,
/// circle_diameter_mm, margin_mm, thickness_mm, light_albedo, dark_albedo, pose: {xyz, ypr} }.
CalibrationTarget LoadCalibrationTarget(const YamlNode& node);

}  // namespace povscan
