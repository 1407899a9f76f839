// Calibration target detection on synthetic images with the sensor model's noise.

#include "calib/target_detection.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace povscan::calib
