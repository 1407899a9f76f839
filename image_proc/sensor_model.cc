#include "image_proc/sensor_model.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/error.h"
#include "image_proc/image_codecs_internal.h"

namespace povscan::image_proc {

bool IsIdeal(const SensorParams& p) {
  const SensorParams ideal;
  return p.psf_sigma_px == ideal.psf_sigma_px && p.ambient == ideal.ambient &&
         p.full_well_e == ideal.full_well_e && p.dark_offset_dn == ideal.dark_offset_dn &&
         p.speckle_contrast == ideal.speckle_contrast && p.bit_depth == ideal.bit_depth;
}

SensorParams SensorPreset(const std::string& name, const std::string& source) {
  SensorParams p;
  if (name == "none") return p;
  if (name == "low") {
    p.psf_sigma_px = 0.3;
    p.ambient = 0.002;
    p.full_well_e = 40000;
    p.read_noise_e = 3;
    p.dark_offset_dn = 4;
    p.speckle_contrast = 0.02;
    p.speckle_grain_px = 1.0;
    p.bit_depth = 12;
    return p;
  }
  if (name == "industrial_cmos") {
    // A typical 10-bit global-shutter industrial CMOS (EMVA 1288 data sheets of 2/3" sensors):
    // about 10 ke- full well, 6 e- read noise, a small dark offset.
    p.psf_sigma_px = 0.5;
    p.ambient = 0.01;
    p.full_well_e = 10000;
    p.read_noise_e = 6;
    p.dark_offset_dn = 4;
    p.speckle_contrast = 0.05;
    p.speckle_grain_px = 1.5;
    p.bit_depth = 10;
    return p;
  }
  if (name == "high") {
    p.psf_sigma_px = 0.8;
    p.ambient = 0.03;
    p.full_well_e = 4000;
    p.read_noise_e = 15;
    p.dark_offset_dn = 8;
    p.speckle_contrast = 0.15;
    p.speckle_grain_px = 2.0;
    p.bit_depth = 8;
    return p;
  }
  throw Error(
      source,
      Str("unknown sensor preset '", name, "'; expected none | low | industrial_cmos | high"));
}

SensorParams LoadSensorParams(const YamlNode& node) {
  YamlMap m(node);
  SensorParams p;
  if (auto n = m.Maybe("preset")) p = SensorPreset(n->AsString(), n->Source());
  // Blur kernels are about 8 sigma wide and cost that much per pixel: a sigma past 50 px is no
  // sensor and would make one image's work unbounded.
  m.Get("psf_sigma_px", &p.psf_sigma_px, Between(0, kMaxBlurSigmaPx));
  m.Get("ambient", &p.ambient, Between(0, 1));
  m.Get("full_well_e", &p.full_well_e, NonNegative());
  m.Get("read_noise_e", &p.read_noise_e, NonNegative());
  m.Get("dark_offset_dn", &p.dark_offset_dn, NonNegative());
  m.Get("speckle_contrast", &p.speckle_contrast, Between(0, 1));
  m.Get("speckle_grain_px", &p.speckle_grain_px, {0, kMaxBlurSigmaPx, false, true});
  if (auto n = m.Maybe("bit_depth")) {
    const long long b = n->AsInt();
    POVSCAN_THROW_UNLESS(b == 8 || b == 10 || b == 12 || b == 16,
                         n->Source(),
                         "value ",
                         b,
                         " is not a bit depth; expected 8, 10, 12 or 16");
    p.bit_depth = static_cast<int>(b);
  }
  if (auto n = m.Maybe("seed")) {
    const long long seed = n->AsInt();  // |seed| < 2^53: AsInt refuses what a double cannot hold
    POVSCAN_THROW_UNLESS(
        seed >= 0, n->Source(), "value ", seed, " is not a seed; expected a whole number >= 0");
    p.seed = static_cast<uint64_t>(seed);
  }
  m.Finish();
  POVSCAN_THROW_UNLESS(p.read_noise_e == 0 || p.full_well_e > 0,
                       node.Source(),
                       "read_noise_e needs full_well_e > 0 (electrons need a full-well scale)");
  return p;
}

cv::Mat ApplySensor(const cv::Mat& irradiance, const SensorParams& p, uint64_t image_seed) {
  POVSCAN_THROW_UNLESS(irradiance.type() == CV_32FC1, "ApplySensor", "expected a CV_32FC1 image");
  std::mt19937_64 rng(p.seed * 0x9E3779B97F4A7C15ull ^ image_seed);
  cv::Mat x;
  irradiance.convertTo(x, CV_64F);
  // 1. PSF.
  if (p.psf_sigma_px > 0)
    cv::GaussianBlur(x, x, cv::Size(0, 0), p.psf_sigma_px, p.psf_sigma_px, cv::BORDER_REFLECT);
  // 2. Ambient.
  x += p.ambient;
  const double max_dn = std::pow(2.0, p.bit_depth) - 1;
  // Work in electrons when a full well is given, else in units of full scale.
  const double scale_e = p.full_well_e > 0 ? p.full_well_e : 1.0;
  x *= scale_e;
  // 3. Shot noise and 4. read noise (electrons).
  if (p.full_well_e > 0) {
    std::normal_distribution<double> read(0, p.read_noise_e);
    for (int r = 0; r < x.rows; ++r) {
      double* row = x.ptr<double>(r);
      for (int c = 0; c < x.cols; ++c) {
        const double mean = std::max(0.0, row[c]);
        double e;
        if (mean < 1000) {
          e = static_cast<double>(std::poisson_distribution<long>(mean)(rng));
        } else {  // the normal limit of the Poisson distribution
          e = mean + std::sqrt(mean) * std::normal_distribution<double>(0, 1)(rng);
        }
        row[c] = e + (p.read_noise_e > 0 ? read(rng) : 0.0);
      }
    }
  }
  // 5. Speckle: a correlated unit-variance field.
  if (p.speckle_contrast > 0) {
    cv::Mat n(x.size(), CV_64F);
    std::normal_distribution<double> g(0, 1);
    for (int r = 0; r < n.rows; ++r)
      for (int c = 0; c < n.cols; ++c) n.at<double>(r, c) = g(rng);
    cv::GaussianBlur(
        n, n, cv::Size(0, 0), p.speckle_grain_px, p.speckle_grain_px, cv::BORDER_REFLECT);
    cv::Scalar mean, stddev;
    cv::meanStdDev(n, mean, stddev);
    n = (n - mean[0]) / std::max(1e-12, stddev[0]);
    x = x.mul(1.0 + p.speckle_contrast * n);
  }
  // 6. Quantisation with saturation: gain maps the full well (or full scale) to max_dn.
  cv::Mat dn(x.size(), CV_16UC1);
  const double gain = max_dn / scale_e;
  for (int r = 0; r < x.rows; ++r) {
    const double* in = x.ptr<double>(r);
    uint16_t* out = dn.ptr<uint16_t>(r);
    for (int c = 0; c < x.cols; ++c)
      out[c] = static_cast<uint16_t>(
          std::clamp(std::round(in[c] * gain + p.dark_offset_dn), 0.0, max_dn));
  }
  return dn;
}

cv::Mat NormalizeDigital(const cv::Mat& dn, int bit_depth) {
  cv::Mat f;
  dn.convertTo(f, CV_32F, 1.0 / (std::pow(2.0, bit_depth) - 1));
  return f;
}

void WriteDigitalImage(const cv::Mat& dn, int bit_depth, const std::filesystem::path& file) {
  POVSCAN_THROW_UNLESS(dn.type() == CV_16UC1 && dn.isContinuous(),
                       file.string(),
                       "expected a continuous CV_16UC1 image");
  std::string error;
  POVSCAN_THROW_UNLESS(
      internal::Codecs().write_digital(file.c_str(), dn, bit_depth, &error), file.string(), error);
}

cv::Mat ReadDigitalImage(const std::filesystem::path& file, int* bit_depth) {
  cv::Mat dn;
  std::string error;
  POVSCAN_THROW_UNLESS(
      internal::Codecs().read_digital(file.c_str(), &dn, bit_depth, &error), file.string(), error);
  return dn;
}

}  // namespace povscan::image_proc
