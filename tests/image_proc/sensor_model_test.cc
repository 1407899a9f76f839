#include "image_proc/sensor_model.h"

#include <cmath>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::image_proc {
namespace {

cv::Mat Uniform(float v, int rows = 200, int cols = 200) {
  return cv::Mat(rows, cols, CV_32FC1, cv::Scalar(v));
}

void MeanStd(const cv::Mat& m, double* mean, double* stddev) {
  cv::Mat f;
  m.convertTo(f, CV_64F);
  cv::Scalar a, s;
  cv::meanStdDev(f, a, s);
  *mean = a[0];
  *stddev = s[0];
}

TEST(SensorModelTest, IdealSensorOnlyQuantises) {
  const cv::Mat dn = ApplySensor(Uniform(0.25f), SensorPreset("none"), 1);
  ASSERT_EQ(dn.type(), CV_16UC1);
  EXPECT_EQ(dn.at<uint16_t>(3, 4), static_cast<uint16_t>(std::round(0.25 * 65535)));
}

TEST(SensorModelTest, RepeatsExactlyFromTheSeed) {
  const SensorParams p = SensorPreset("industrial_cmos");
  const cv::Mat a = ApplySensor(Uniform(0.4f), p, 7), b = ApplySensor(Uniform(0.4f), p, 7);
  const cv::Mat c = ApplySensor(Uniform(0.4f), p, 8);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a, c, cv::NORM_INF), 0);
}

TEST(SensorModelTest, ShotNoiseIsPoisson) {
  SensorParams p;
  p.full_well_e = 10000;
  p.bit_depth = 12;
  double mean, sd;
  MeanStd(ApplySensor(Uniform(0.5f), p, 1), &mean, &sd);
  const double gain = 4095.0 / 10000;
  EXPECT_NEAR(mean, 5000 * gain, 0.5);
  EXPECT_NEAR(sd, std::sqrt(5000.0) * gain, 0.05 * std::sqrt(5000.0) * gain);
  // Few electrons: the exact Poisson branch.
  MeanStd(ApplySensor(Uniform(0.002f), p, 2), &mean, &sd);  // 20 e-
  EXPECT_NEAR(sd, std::sqrt(20.0) * gain, 0.08 * std::sqrt(20.0) * gain);
}

TEST(SensorModelTest, ReadNoiseAndDarkOffset) {
  SensorParams p;
  p.full_well_e = 10000;
  p.read_noise_e = 10;
  p.dark_offset_dn = 100;
  p.bit_depth = 12;
  double mean, sd;
  MeanStd(ApplySensor(Uniform(0.0f), p, 3), &mean, &sd);
  EXPECT_NEAR(mean, 100, 0.1);
  EXPECT_NEAR(sd, 10 * 4095.0 / 10000, 0.2);
}

TEST(SensorModelTest, SaturatesAtTheBitDepth) {
  SensorParams p;
  p.bit_depth = 8;
  const cv::Mat dn = ApplySensor(Uniform(2.0f, 4, 4), p, 1);
  EXPECT_EQ(dn.at<uint16_t>(0, 0), 255);
  p.ambient = 0.5;
  EXPECT_EQ(ApplySensor(Uniform(0.0f, 4, 4), p, 1).at<uint16_t>(0, 0), 128);  // round(127.5)
}

TEST(SensorModelTest, PsfSpreadsAPointBySigma) {
  SensorParams p;
  p.psf_sigma_px = 1.5;
  cv::Mat img = Uniform(0.0f, 41, 41);
  img.at<float>(20, 20) = 1.0f;
  const cv::Mat f = NormalizeDigital(ApplySensor(img, p, 1), 16);
  double sum = 0, m2 = 0;
  for (int c = 0; c < 41; ++c) {
    sum += f.at<float>(20, c);
    m2 += f.at<float>(20, c) * (c - 20.0) * (c - 20.0);
  }
  EXPECT_NEAR(std::sqrt(m2 / sum), 1.5, 0.05);
}

TEST(SensorModelTest, SpeckleHasItsContrastAndGrain) {
  SensorParams p;
  p.speckle_contrast = 0.1;
  p.speckle_grain_px = 2.0;
  const cv::Mat f = NormalizeDigital(ApplySensor(Uniform(0.5f, 256, 256), p, 4), 16);
  double mean, sd;
  MeanStd(f, &mean, &sd);
  EXPECT_NEAR(sd / mean, 0.1, 0.005);
  // Neighbouring pixels are strongly correlated for a 2 px grain.
  double num = 0, den = 0;
  for (int r = 0; r < 256; ++r)
    for (int c = 0; c + 1 < 256; ++c) {
      num += (f.at<float>(r, c) - mean) * (f.at<float>(r, c + 1) - mean);
      den += (f.at<float>(r, c) - mean) * (f.at<float>(r, c) - mean);
    }
  EXPECT_GT(num / den, 0.8);
}

TEST(SensorModelTest, DigitalImagesKeepTheirBitDepthOnDisk) {
  const auto dir = test::TempDir("io");
  const cv::Mat dn = ApplySensor(Uniform(0.3f, 16, 24), SensorPreset("industrial_cmos"), 5);
  for (const char* name : {"img.tif", "img.png"}) {
    WriteDigitalImage(dn, 10, dir / name);
    int bits = 0;
    const cv::Mat back = ReadDigitalImage(dir / name, &bits);
    EXPECT_EQ(bits, 10) << name;
    EXPECT_EQ(cv::norm(back, dn, cv::NORM_INF), 0) << name;
  }
}

TEST(SensorModelTest, YamlPresetsAndOverrides) {
  const SensorParams p =
      LoadSensorParams(LoadYamlString("preset: industrial_cmos\nread_noise_e: 9"));
  EXPECT_EQ(p.bit_depth, 10);
  EXPECT_EQ(p.read_noise_e, 9);
  EXPECT_THROW(LoadSensorParams(LoadYamlString("preset: webcam")), Error);
  EXPECT_THROW(LoadSensorParams(LoadYamlString("bit_depth: 9")), Error);
  EXPECT_THROW(LoadSensorParams(LoadYamlString("read_noise_e: 3")), Error);  // no full well
  EXPECT_THROW(LoadSensorParams(LoadYamlString("gain: 3")), Error);
  // A blur wider than 50 px is no sensor, and its kernel would make one image's work unbounded.
  EXPECT_THROW(LoadSensorParams(LoadYamlString("psf_sigma_px: 1e6")), Error);
  EXPECT_THROW(LoadSensorParams(LoadYamlString("speckle_grain_px: 1e300")), Error);
  EXPECT_EQ(LoadSensorParams(LoadYamlString("psf_sigma_px: 50")).psf_sigma_px, 50);
}

}  // namespace
}  // namespace povscan::image_proc
