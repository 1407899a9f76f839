#include "core/calibration_target.h"

#include "core/error.h"
#include "core/scene.h"

namespace povscan {

std::vector<Eigen::Vector3d> CalibrationTarget::Features_T() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(static_cast<size_t>(cols * rows));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out.emplace_back(c * pitch_mm, r * pitch_mm, 0);
  return out;
}

std::array<Eigen::Vector3d, 2> CalibrationTarget::PlateBox_T() const {
  // A chessboard's outer squares reach one pitch past the outer corners.
  const double pad =
      (pattern == TargetPattern::kChessboard ? pitch_mm : 0.5 * pitch_mm) + margin_mm;
  return {Eigen::Vector3d(-pad, -pad, -thickness_mm),
          Eigen::Vector3d((cols - 1) * pitch_mm + pad, (rows - 1) * pitch_mm + pad, 0)};
}

std::string CalibrationTarget::Describe() const {
  return Str(pattern == TargetPattern::kChessboard ? "chessboard " : "circle grid ",
             cols,
             "x",
             rows,
             ", pitch ",
             pitch_mm,
             " mm");
}

void CheckTargetInWorld(const YamlNode& node,
                        const std::vector<Eigen::Vector3d>& corners_W,
                        const std::optional<YamlNode>& pose) {
  for (const Eigen::Vector3d& p : corners_W) CheckInWorld(pose ? *pose : node, p);
}

CalibrationTarget LoadCalibrationTarget(const YamlNode& node) {
  YamlMap m(node);
  CalibrationTarget t;
  std::string pattern = "chessboard";
  m.GetChoice("pattern", &pattern, {"chessboard", "circle_grid"});
  t.pattern = pattern == "chessboard" ? TargetPattern::kChessboard : TargetPattern::kCircleGrid;
  m.Get("cols", &t.cols, Between(3, 64));
  m.Get("rows", &t.rows, Between(3, 64));
  m.Get("pitch_mm", &t.pitch_mm, TargetLength());
  m.Get("circle_diameter_mm", &t.circle_diameter_mm, TargetLength());
  m.Get("margin_mm", &t.margin_mm, Between(0, kMaxTargetSideMm));
  m.Get("thickness_mm", &t.thickness_mm, TargetLength());
  m.Get("light_albedo", &t.light_albedo, Between(0, 1));
  m.Get("dark_albedo", &t.dark_albedo, Between(0, 1));
  const std::optional<YamlNode> pose = m.Maybe("pose");
  if (pose) t.X_WT = ReadPose(*pose);
  m.Finish();
  const auto [lo, hi] = t.PlateBox_T();
  POVSCAN_THROW_UNLESS(((hi - lo).array() <= kMaxTargetSideMm).all(),
                       node.Source(),
                       "the ",
                       t.Describe(),
                       " plate is ",
                       (hi - lo).x(),
                       " x ",
                       (hi - lo).y(),
                       " mm, more than the ",
                       kMaxTargetSideMm,
                       " mm a target may measure (cols, rows, pitch_mm and margin_mm set it)");
  std::vector<Eigen::Vector3d> corners;
  for (int k = 0; k < 8; ++k)
    corners.push_back(t.X_WT * Eigen::Vector3d(k & 1 ? hi.x() : lo.x(),
                                               k & 2 ? hi.y() : lo.y(),
                                               k & 4 ? hi.z() : lo.z()));
  CheckTargetInWorld(node, corners, pose);
  if (t.pattern == TargetPattern::kChessboard)
    POVSCAN_THROW_UNLESS((t.cols + t.rows) % 2 == 1,
                         node.Source(),
                         "a chessboard needs cols + rows odd (got ",
                         t.cols,
                         " + ",
                         t.rows,
                         "): otherwise a half turn maps it onto itself and its corners cannot be "
                         "told apart");
  else
    POVSCAN_THROW_UNLESS(t.circle_diameter_mm < t.pitch_mm,
                         node.Source(),
                         "circle_diameter_mm (",
                         t.circle_diameter_mm,
                         ") must be below pitch_mm (",
                         t.pitch_mm,
                         ")");
  POVSCAN_THROW_UNLESS(t.light_albedo > t.dark_albedo + 0.1,
                       node.Source(),
                       "light_albedo must exceed dark_albedo by 0.1 or more for any contrast");
  return t;
}

}  // namespace povscan
