#include "image_proc/image_file.h"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>

#include "core/error.h"
#include "image_proc/image_codecs_internal.h"

namespace povscan::image_proc {
namespace internal {

const ImageCodecs& Codecs() {
  static std::once_flag once;
  static const ImageCodecs* codecs = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    const char* env = std::getenv("POVSCAN_IMAGE_CODECS");
    const std::string path = env && *env ? env : POVSCAN_IMAGE_CODECS_MODULE;
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      failure = Str("cannot load the image codecs: ", dlerror());
      return;
    }
    using Entry = const ImageCodecs* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "povscan_image_codecs"));
    if (!entry || entry()->version != kImageCodecsVersion) {
      failure = "not a povscan image-codec plug-in of this version (rebuild povscan)";
      return;
    }
    codecs = entry();
  });
  POVSCAN_THROW_UNLESS(codecs != nullptr,
                       std::getenv("POVSCAN_IMAGE_CODECS") ? "env POVSCAN_IMAGE_CODECS"
                                                           : POVSCAN_IMAGE_CODECS_MODULE,
                       failure);
  return *codecs;
}

}  // namespace internal

void LoadImageCodecs() { internal::Codecs(); }

cv::Mat ReadImageFile(const std::filesystem::path& file) {
  cv::Mat out;
  std::string error;
  internal::Codecs().read(file.c_str(), &out, &error);
  return out;
}

void WriteImageFile(const std::filesystem::path& file, const cv::Mat& image) {
  std::string error;
  POVSCAN_THROW_UNLESS(internal::Codecs().write(file.c_str(), image, &error), file.string(), error);
}

std::vector<uint8_t> EncodeImage(const std::string& ext,
                                 const cv::Mat& image,
                                 const std::string& what) {
  std::vector<uint8_t> bytes;
  std::string error;
  POVSCAN_THROW_UNLESS(internal::Codecs().encode(ext.c_str(), image, &bytes, &error), what, error);
  return bytes;
}

void WriteDescribedImage(const std::filesystem::path& file,
                         const cv::Mat& image,
                         const std::string& description) {
  std::string error;
  POVSCAN_THROW_UNLESS(internal::Codecs().write_described(file.c_str(), image, description, &error),
                       file.string(),
                       error);
}

cv::Mat ReadDescribedImage(const std::filesystem::path& file, std::string* description) {
  cv::Mat out;
  std::string error;
  POVSCAN_THROW_UNLESS(internal::Codecs().read_described(file.c_str(), &out, description, &error),
                       file.string(),
                       error);
  return out;
}

}  // namespace povscan::image_proc
