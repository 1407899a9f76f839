// Calibration target detection on synthetic images with the sensor model's noise.

#include "calib/target_detection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "image_proc/sensor_model.h"

namespace povscan::calib {
namespace {

// A 9 x 7 circle grid of 2.5 mm discs 5 mm apart seen square-on at `px_per_mm`, feature (c, r)
// at (u0 + s c p, v0 - s r p) (x_T then y_T clockwise), the first disc half the size as
// scene_gen/calibration_scene.cc draws it; area-sampled 8 x 8 per pixel. Value: albedo x 0.9.
cv::Mat CircleGrid(const CalibrationTarget& t, double px_per_mm, cv::Point2d origin) {
  constexpr int k = 8;
  cv::Mat fine(400 * k, 480 * k, CV_32FC1, cv::Scalar(t.light_albedo * 0.9));
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const double d = (r == 0 && c == 0 ? 0.5 : 1.0) * t.circle_diameter_mm;
      const cv::Point2d centre(origin.x + px_per_mm * c * t.pitch_mm,
                               origin.y - px_per_mm * r * t.pitch_mm);
      cv::circle(fine,
                 cv::Point(static_cast<int>(std::lround(k * centre.x + 0.5 * (k - 1))),
                           static_cast<int>(std::lround(k * centre.y + 0.5 * (k - 1)))),
                 static_cast<int>(std::lround(0.5 * k * px_per_mm * d)),
                 cv::Scalar(t.dark_albedo * 0.9),
                 cv::FILLED);
    }
  cv::Mat img;
  cv::resize(fine, img, cv::Size(480, 400), 0, 0, cv::INTER_AREA);
  return img;
}

// Through industrial_cmos (shot and read noise, speckle, 10 bits) the grid is still found, in
// OpenCV order, every centre within 0.2 px of the drawn one, over several noise seeds. The
// noise makes many small dark blobs that confuse the grid search at the smallest blob area.
TEST(TargetDetectionTest, CircleGridThroughTheSensorModel) {
  CalibrationTarget t;
  t.pattern = TargetPattern::kCircleGrid;
  t.cols = 9;
  t.rows = 7;
  t.pitch_mm = 5;
  t.circle_diameter_mm = 2.5;
  const double s = 9.2;
  const cv::Point2d origin(55.3, 330.6);
  const cv::Mat ideal = CircleGrid(t, s, origin);
  const auto sensor = image_proc::SensorPreset("industrial_cmos");
  for (uint64_t seed : {1u, 2u, 3u, 4u}) {
    const cv::Mat noisy = image_proc::NormalizeDigital(image_proc::ApplySensor(ideal, sensor, seed),
                                                       sensor.bit_depth);
    for (const cv::Mat* img : {&ideal, &noisy}) {
      const auto found = DetectTarget(*img, t, CornerRefinement::kNone);
      ASSERT_TRUE(found) << "seed " << seed << (img == &ideal ? " ideal" : " noisy");
      ASSERT_EQ(found->size(), 63u);
      double worst = 0;
      for (int r = 0; r < t.rows; ++r)
        for (int c = 0; c < t.cols; ++c) {
          const Eigen::Vector2d truth(origin.x + s * c * t.pitch_mm, origin.y - s * r * t.pitch_mm);
          const double e = ((*found)[r * t.cols + c] - truth).norm();
          worst = std::max(worst, e);
        }
      EXPECT_LT(worst, 0.2) << "seed " << seed << (img == &ideal ? " ideal" : " noisy");
    }
  }
}

// A board of `cols` x `rows` inner corners at integer board coordinates (0..cols-1, 0..rows-1),
// with a light margin around its squares, seen through the homography `H` (board plane to image)
// and area-sampled k x k per pixel: the image of a printed board in perspective. Square (i, j)
// (x in [i, i + 1]) is light when i + j is even; values 0.1 and 0.9.
cv::Mat ChessboardThrough(const Eigen::Matrix3d& H, cv::Size size, int cols, int rows, int k = 8) {
  const Eigen::Matrix3d Hinv = H.inverse();
  cv::Mat img(size, CV_32FC1);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      double sum = 0;
      for (int b = 0; b < k; ++b)
        for (int a = 0; a < k; ++a) {
          const Eigen::Vector3d q =
              Hinv * Eigen::Vector3d(u - 0.5 + (a + 0.5) / k, v - 0.5 + (b + 0.5) / k, 1);
          const double x = q.x() / q.z(), y = q.y() / q.z();
          const int i = static_cast<int>(std::floor(x)), j = static_cast<int>(std::floor(y));
          const bool board = i >= -1 && i < cols && j >= -1 && j < rows;
          sum += !board || (i + j + 2) % 2 == 0 ? 0.9 : 0.1;
        }
      img.at<float>(v, u) = static_cast<float>(sum / (k * k));
    }
  return img;
}

// The image of board point (x, y) under H.
Eigen::Vector2d Through(const Eigen::Matrix3d& H, double x, double y) {
  const Eigen::Vector3d q = H * Eigen::Vector3d(x, y, 1);
  return q.head<2>() / q.z();
}

// The RMS distance of each found corner from the nearest true one (the walk is tested above).
double CornerRms(const std::vector<Eigen::Vector2d>& found,
                 const Eigen::Matrix3d& H,
                 int cols,
                 int rows) {
  double ss = 0;
  for (const auto& p : found) {
    double best = 1e300;
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < cols; ++i) best = std::min(best, (p - Through(H, i, j)).squaredNorm());
    ss += best;
  }
  return std::sqrt(ss / static_cast<double>(found.size()));
}

// A 7 x 6 corner board of 4 mm squares.
CalibrationTarget SmallBoard() {
  CalibrationTarget t;
  t.cols = 7;
  t.rows = 6;
  t.pitch_mm = 4;
  return t;
}

// The board turned, sheared and in perspective (w from 0.90 to 1.07 over it, squares 25-40 px).
Eigen::Matrix3d PerspectiveView() {
  const double a = 0.4;
  Eigen::Matrix3d H;
  H << 30 * std::cos(a), -33 * std::sin(a + 0.1), 151.3, 30 * std::sin(a), 33 * std::cos(a + 0.1),
      57.8, 0.012, -0.02, 1;
  return H;
}

// A board turned, sheared and in perspective (w from 0.90 to 1.07 over it, squares 25-40 px): the
// symmetry fit puts each corner within 0.015 px of the truth from a start 1.5 px off (measured
// 0.011); through DetectTarget the board's RMS is far below findChessboardCornersSB's own (0.0032
// against 0.047 px), and through industrial_cmos's noise still lower (0.133 against 0.195 px).
TEST(TargetDetectionTest, SymmetryRefinementFindsTheCornersUnderPerspective) {
  const CalibrationTarget t = SmallBoard();
  const Eigen::Matrix3d H = PerspectiveView();
  const cv::Mat ideal = ChessboardThrough(H, cv::Size(400, 360), t.cols, t.rows);
  double worst = 0;
  for (int j = 0; j < t.rows; ++j)
    for (int i = 0; i < t.cols; ++i) {
      const Eigen::Vector2d truth = Through(H, i, j);
      const auto c = RefineCornerBySymmetry(
          ideal, truth + Eigen::Vector2d(1.2, -0.9), 10, 2, Eigen::Vector2d::Zero());
      ASSERT_TRUE(c) << i << "," << j;
      worst = std::max(worst, (c->corner - truth).norm());
    }
  EXPECT_LT(worst, 0.015);
  const auto sensor = image_proc::SensorPreset("industrial_cmos");
  const cv::Mat noisy =
      image_proc::NormalizeDigital(image_proc::ApplySensor(ideal, sensor, 7), sensor.bit_depth);
  for (const cv::Mat* img : {&ideal, &noisy}) {
    const auto plain = DetectTarget(*img, t, CornerRefinement::kNone);
    const auto refined = DetectTarget(*img, t, CornerRefinement::kSymmetry);
    ASSERT_TRUE(plain && refined);
    const double e_plain = CornerRms(*plain, H, t.cols, t.rows),
                 e_refined = CornerRms(*refined, H, t.cols, t.rows);
    std::cout << (img == &ideal ? "ideal" : "noisy") << ": findChessboardCornersSB " << e_plain
              << " px, symmetry " << e_refined << " px\n";
    EXPECT_LT(e_refined, img == &ideal ? 0.005 : 0.85 * e_plain);
  }
}

// The perspective board lit unevenly, as the flood light at the probe lights a tilted plate: a
// brightness falling off by 1e-3 of itself per px across the image (0.15 over 150 px, three times
// the median gradient fitted on #13's views). Held at no shading, the fit's centre of symmetry
// moves by about 26 g px (measured 0.027 px worst); fitted with each corner, every corner stays
// within the unshaded tolerance (0.011). Through DetectTarget, under the shading its squares
// measure, the board is as close as unshaded, 0.0032 px RMS (0.0048 before the smoothing's shift
// of sigma^2 b was taken back; 0.021 with the shading held at 0).
TEST(TargetDetectionTest, SymmetryRefinementFitsTheShading) {
  const CalibrationTarget t = SmallBoard();
  const Eigen::Matrix3d H = PerspectiveView();
  cv::Mat img = ChessboardThrough(H, cv::Size(400, 360), t.cols, t.rows);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u)
      img.at<float>(v, u) *= static_cast<float>(1 - 1e-3 * (0.8 * (u - 200) + 0.6 * (v - 180)));
  double worst_fitted = 0, worst_held = 0;
  for (int j = 0; j < t.rows; ++j)
    for (int i = 0; i < t.cols; ++i) {
      const Eigen::Vector2d truth = Through(H, i, j), start = truth + Eigen::Vector2d(-0.7, 1.1);
      const auto fitted = RefineCornerBySymmetry(img, start, 10);
      const auto held = RefineCornerBySymmetry(img, start, 10, 2, Eigen::Vector2d::Zero());
      ASSERT_TRUE(fitted && held) << i << "," << j;
      worst_fitted = std::max(worst_fitted, (fitted->corner - truth).norm());
      worst_held = std::max(worst_held, (held->corner - truth).norm());
    }
  std::cout << "shaded board: worst corner " << worst_fitted << " px fitted, " << worst_held
            << " px held at no shading\n";
  EXPECT_LT(worst_fitted, 0.015);
  EXPECT_GT(worst_held, 0.02);
  const auto found = DetectTarget(img, t, CornerRefinement::kSymmetry);
  ASSERT_TRUE(found);
  const double rms = CornerRms(*found, H, t.cols, t.rows);
  std::cout << "shaded board through DetectTarget: " << rms << " px\n";
  EXPECT_LT(rms, 0.004);
}

// A board whose first column of corners lies 10-18 px from the image's left edge: those corners
// get a smaller window and smoothing, or keep the detector's position under 12 px, and every
// corner is within 0.03 px of the truth (measured 0.024), the board closer than
// findChessboardCornersSB's on the whole.
TEST(TargetDetectionTest, SymmetryRefinementNearTheImageEdge) {
  CalibrationTarget t;
  t.cols = 7;
  t.rows = 6;
  t.pitch_mm = 4;
  Eigen::Matrix3d H;
  H << 30, 1.5, 10.6, -1.2, 30, 40.3, 0, 0, 1;
  const cv::Mat img = ChessboardThrough(H, cv::Size(260, 230), t.cols, t.rows);
  const auto refined = DetectTarget(img, t, CornerRefinement::kSymmetry);
  const auto plain = DetectTarget(img, t, CornerRefinement::kNone);
  ASSERT_TRUE(refined && plain);
  double worst = 0;
  for (const auto& p : *refined) {
    double best = 1e300;
    for (int j = 0; j < t.rows; ++j)
      for (int i = 0; i < t.cols; ++i) best = std::min(best, (p - Through(H, i, j)).norm());
    worst = std::max(worst, best);
  }
  std::cout << "near the edge: worst corner " << worst << " px\n";
  EXPECT_LT(worst, 0.03);
  EXPECT_LT(CornerRms(*refined, H, t.cols, t.rows), CornerRms(*plain, H, t.cols, t.rows));
}

// A start too far from any corner (inside a square, on a single edge), too close to the border or
// with too small a window is refused.
TEST(TargetDetectionTest, SymmetryRefinementRefusesWhatIsNotACorner) {
  Eigen::Matrix3d H;
  H << 30, 0, 100, 0, 30, 100, 0, 0, 1;
  const cv::Mat img = ChessboardThrough(H, cv::Size(240, 240), 5, 5, 4);
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(115, 115), 10));  // inside a square
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(115, 130), 10));  // on one edge
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(std::nan(""), 130), 10));
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(130, 130), 1e9));
  cv::Mat bad = img.clone();
  bad.at<float>(130, 131) = std::numeric_limits<float>::infinity();
  EXPECT_FALSE(RefineCornerBySymmetry(bad, Eigen::Vector2d(130, 130), 10));
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(5, 100), 10));
  EXPECT_FALSE(RefineCornerBySymmetry(img, Eigen::Vector2d(130, 130), 1.5));
  const auto c = RefineCornerBySymmetry(img, Eigen::Vector2d(130.6, 129.5), 10);
  ASSERT_TRUE(c);
  EXPECT_LT((c->corner - Eigen::Vector2d(130, 130)).norm(), 0.005);
}

}  // namespace
}  // namespace povscan::calib
