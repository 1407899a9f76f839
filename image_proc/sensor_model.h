#pragma once
// The sensor model: turns a render (the ideal irradiance, 1 = full scale) into what a real CMOS
// camera delivers, in this order:
//   1. optical point-spread function: Gaussian blur of sigma psf_sigma_px;
//   2. ambient light: a uniform level added to the irradiance;
//   3. photon shot noise: Poisson in electrons, full scale = full_well_e;
//   4. read noise (Gaussian, electrons) and a dark offset (digital numbers);
//   5. laser speckle: multiplicative, 1 + contrast * n(x), n a unit-variance Gaussian field
//      correlated over speckle_grain_px (white noise blurred by a Gaussian and renormalised);
//   6. quantisation to bit_depth bits with saturation.
// Every random draw comes from `seed` (and the per-image seed passed to Apply), so a run repeats
// exactly. EMVA 1288 describes the same linear camera model (shot, read, dark, quantisation).

#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "core/yaml_reader.h"

namespace povscan::image_proc {

/// The widest blur the model accepts (psf_sigma_px, speckle_grain_px), px.
constexpr double kMaxBlurSigmaPx = 50;

/// Sensor parameters; the defaults are an ideal sensor (no blur, no noise, 16-bit).
struct SensorParams {
  double psf_sigma_px{0};      ///< Optical blur, px (0 = none; at most kMaxBlurSigmaPx).
  double ambient{0};           ///< Ambient light, fraction of full scale.
  double full_well_e{0};       ///< Electrons at full scale (0 = no shot noise).
  double read_noise_e{0};      ///< Read noise, electrons RMS (needs full_well_e > 0).
  double dark_offset_dn{0};    ///< Dark offset, digital numbers.
  double speckle_contrast{0};  ///< Speckle contrast (std of the multiplicative factor).
  double speckle_grain_px{1};  ///< Speckle correlation length, px.
  int bit_depth{16};           ///< 8, 10, 12 or 16 bits.
  uint64_t seed{1};            ///< Base seed of every draw (in YAML a whole number 0 .. 2^53 - 1).
};

/// True when `params` change nothing: no blur, no ambient, no noise, no offset, 16 bits.
bool IsIdeal(const SensorParams& params);

/// Named presets: none (ideal), low, industrial_cmos (a typical 10-bit industrial CMOS), high.
SensorParams SensorPreset(const std::string& name, const std::string& source = "sensor.preset");

/// Loads `sensor:` ({ preset: NAME, then any field to override }); unknown keys are errors.
SensorParams LoadSensorParams(const YamlNode& node);

/// Applies the model to `irradiance` (CV_32FC1, 1 = full scale). Returns the digital image as
/// CV_16UC1 holding values 0 .. 2^bit_depth - 1. `image_seed` distinguishes images of one run.
cv::Mat ApplySensor(const cv::Mat& irradiance, const SensorParams& params, uint64_t image_seed);

/// The digital image as CV_32FC1 with 1 = the largest digital number.
cv::Mat NormalizeDigital(const cv::Mat& dn, int bit_depth);

/// Writes a digital image as TIFF or PNG with OpenImageIO, keeping its bit depth
/// (oiio:BitsPerSample = bit_depth). Throws Error if it cannot.
void WriteDigitalImage(const cv::Mat& dn, int bit_depth, const std::filesystem::path& file);

/// Reads an image written by WriteDigitalImage; returns CV_16UC1 and sets *bit_depth.
cv::Mat ReadDigitalImage(const std::filesystem::path& file, int* bit_depth);

}  // namespace povscan::image_proc
