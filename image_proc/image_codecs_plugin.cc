// The image-codec plug-in (libpovscan_image_codecs.so): OpenCV's imgcodecs and OpenImageIO behind
// a C entry point, loaded by image_file.cc on first use (see image_file.h for why).

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "image_proc/image_codecs_internal.h"

namespace {

using povscan::image_proc::internal::ImageCodecs;

bool Read(const char* path, cv::Mat* out, std::string* error) {
  try {
    *out = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const std::exception& e) {
    *error = e.what();
    return false;
  }
  if (out->empty()) *error = "missing or unreadable image";
  return !out->empty();
}

bool Write(const char* path, const cv::Mat& image, std::string* error) {
  try {
    if (cv::imwrite(path, image)) return true;
    *error = "cannot write image";
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

bool Encode(const char* ext,
            const cv::Mat& image,
            std::vector<uint8_t>* bytes,
            std::string* error) {
  try {
    if (cv::imencode(ext, image, *bytes)) return true;
    *error = std::string("cannot encode as ") + ext;
  } catch (const std::exception& e) {
    *error = e.what();
  }
  return false;
}

bool WriteDigital(const char* path, const cv::Mat& dn, int bit_depth, std::string* error) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    *error = "no OpenImageIO writer for this file type";
    return false;
  }
  OIIO::ImageSpec spec(dn.cols, dn.rows, 1, OIIO::TypeDesc::UINT16);
  spec.attribute("oiio:BitsPerSample", bit_depth);
  // PNG has no 10- or 12-bit samples: the depth is also recorded in the description, which
  // both PNG and TIFF keep.
  spec.attribute("ImageDescription", "povscan bit_depth=" + std::to_string(bit_depth));
  if (!out->open(path, spec)) {
    *error = "cannot write: " + out->geterror();
    return false;
  }
  // OpenImageIO scales to the file's bit depth: give it values in the full 16-bit range.
  cv::Mat full;
  dn.convertTo(full, CV_16U, 65535.0 / (std::pow(2.0, bit_depth) - 1));
  if (!out->write_image(OIIO::TypeDesc::UINT16, full.data)) {
    *error = "cannot write: " + out->geterror();
    return false;
  }
  out->close();
  return true;
}

bool ReadDigital(const char* path, cv::Mat* dn, int* bit_depth, std::string* error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    *error = "cannot read image: " + OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 1) {
    *error = "expected one channel, got " + std::to_string(spec.nchannels);
    return false;
  }
  int bits = spec.get_int_attribute("oiio:BitsPerSample", 16);
  const std::string desc = spec.get_string_attribute("ImageDescription");
  if (const auto at = desc.find("povscan bit_depth="); at != std::string::npos)
    bits = std::stoi(desc.substr(at + 18));
  cv::Mat full(spec.height, spec.width, CV_16UC1);
  if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT16, full.data)) {
    *error = "cannot read image: " + in->geterror();
    return false;
  }
  in->close();
  full.convertTo(*dn, CV_16U, (std::pow(2.0, bits) - 1) / 65535.0);
  *bit_depth = bits;
  return true;
}

bool WriteDescribed(const char* path,
                    const cv::Mat& image,
                    const std::string& description,
                    std::string* error) {
  const bool is_float = image.type() == CV_32FC1;
  if (!is_float && image.type() != CV_16UC1) {
    *error = "expected a one-channel float or 16-bit image";
    return false;
  }
  auto out = OIIO::ImageOutput::create(path);
  if (!out) {
    *error = "no OpenImageIO writer for this file type";
    return false;
  }
  const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT16;
  OIIO::ImageSpec spec(image.cols, image.rows, 1, type);
  spec.attribute("ImageDescription", description);
  const cv::Mat dense = image.isContinuous() ? image : image.clone();
  if (!out->open(path, spec) || !out->write_image(type, dense.data)) {
    *error = "cannot write: " + out->geterror();
    return false;
  }
  out->close();
  return true;
}

bool ReadDescribed(const char* path, cv::Mat* image, std::string* description, std::string* error) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    *error = "cannot read image: " + OIIO::geterror();
    return false;
  }
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels != 1) {
    *error = "expected one channel, got " + std::to_string(spec.nchannels);
    return false;
  }
  *description = spec.get_string_attribute("ImageDescription");
  cv::Mat f(spec.height, spec.width, CV_32FC1);
  if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, f.data)) {
    *error = "cannot read image: " + in->geterror();
    return false;
  }
  in->close();
  *image = f;
  return true;
}

const ImageCodecs kCodecs = {povscan::image_proc::internal::kImageCodecsVersion,
                             Read,
                             Write,
                             WriteDigital,
                             ReadDigital,
                             WriteDescribed,
                             ReadDescribed,
                             Encode};

}  // namespace

extern "C" __attribute__((visibility("default"))) const ImageCodecs* povscan_image_codecs() {
  return &kCodecs;
}
