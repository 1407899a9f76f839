#pragma once
// Internal to image_proc: the C entry point of the image-codec plug-in (image_codecs_plugin.cc),
// resolved with dlsym by image_file.cc. Each function returns false with *error set on failure.

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace povscan::image_proc::internal {

/// The plug-in's functions; `version` is kImageCodecsVersion.
struct ImageCodecs {
  int version;
  bool (*read)(const char* path, cv::Mat* out, std::string* error);
  bool (*write)(const char* path, const cv::Mat& image, std::string* error);
  bool (*write_digital)(const char* path, const cv::Mat& dn, int bit_depth, std::string* error);
  bool (*read_digital)(const char* path, cv::Mat* dn, int* bit_depth, std::string* error);
  bool (*write_described)(const char* path,
                          const cv::Mat& image,
                          const std::string& description,
                          std::string* error);
  bool (*read_described)(const char* path,
                         cv::Mat* image,
                         std::string* description,
                         std::string* error);
  bool (*encode)(const char* ext,
                 const cv::Mat& image,
                 std::vector<uint8_t>* bytes,
                 std::string* error);
};

/// Bumped whenever ImageCodecs changes, so that a stale plug-in is refused.
constexpr int kImageCodecsVersion = 3;

/// The plug-in; image_file.cc calls it through.
const ImageCodecs& Codecs();

}  // namespace povscan::image_proc::internal

/// The symbol the plug-in exports.
extern "C" const povscan::image_proc::internal::ImageCodecs* povscan_image_codecs();
