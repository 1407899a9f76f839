#pragma once
// Image files. The codecs (OpenCV's imgcodecs for PNG, OpenImageIO for bit-depth TIFF/PNG) live in
// a plug-in, libpovscan_image_codecs.so, that is loaded on the first image read or written:
// together they pull in about 230 shared libraries (GDAL, FFmpeg, OpenVDB, GStreamer, ...), whose
// loading and relocation cost every povscan run about half a second, so commands that touch no
// image (robot fk, plan, probe-info) never load them.

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace povscan::image_proc {

/// Reads an image as stored (cv::IMREAD_UNCHANGED: 16-bit stays 16-bit); empty if the file is
/// missing or not a readable image.
cv::Mat ReadImageFile(const std::filesystem::path& file);

/// Writes `image` in the format the extension names (.png: 8- or 16-bit). Throws Error naming
/// the file if it cannot be written.
void WriteImageFile(const std::filesystem::path& file, const cv::Mat& image);

/// Encodes `image` in memory in the format `ext` names (".png"), as WriteImageFile would write it.
/// Throws Error naming `what` if it cannot be encoded.
std::vector<uint8_t> EncodeImage(const std::string& ext,
                                 const cv::Mat& image,
                                 const std::string& what);

/// Writes a one-channel float (CV_32FC1, as a float TIFF) or 16-bit (CV_16UC1) image with
/// `description` in its ImageDescription tag, which TIFF and PNG both keep. Throws Error naming the
/// file if it cannot be written.
void WriteDescribedImage(const std::filesystem::path& file,
                         const cv::Mat& image,
                         const std::string& description);

/// Reads a one-channel image as CV_32FC1 (16-bit samples scaled to 0..1, float samples as stored)
/// and its ImageDescription. Throws Error naming the file if it cannot be read.
cv::Mat ReadDescribedImage(const std::filesystem::path& file, std::string* description);

/// Loads the codec plug-in now (it loads itself on first use otherwise); throws Error if it cannot
/// be loaded. Its path: env POVSCAN_IMAGE_CODECS, else the one built with this program.
void LoadImageCodecs();

}  // namespace povscan::image_proc
