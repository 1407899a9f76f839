#pragma once
// What the page reads, in the form it reads it: points as packed binary records, one image's
// stripe (extracted and true) as JSON, images as 8-bit PNG for display, and the encodings the
// self-contained report needs (base64, JSON safe inside a <script> element).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "cloud/ground_truth.h"
#include "cloud/point_cloud.h"
#include "cloud/scan_files.h"

namespace povscan::web {

/// One point as the page receives it: 24 bytes, little-endian (viewer.js reads them as a
/// Float32Array and a Uint32Array over the same buffer).
struct PointRecord {
  float x{0}, y{0}, z{0};  ///< mm, table frame (the part's).
  float error_mm{0};       ///< Signed error against the truth; NaN without one.
  uint32_t frame{0};       ///< Frame index (across the passes of an adaptive scan).
  uint32_t camera{0};      ///< Camera index.
};
static_assert(sizeof(PointRecord) == 24, "the page reads 24-byte records");

/// Appends the records of `points` to `out`, frames shifted by `frame_offset`; `errors` is per
/// point or empty (then NaN).
void AppendRecords(const cloud::PointCloud& points,
                   const std::vector<double>& errors,
                   uint32_t frame_offset,
                   std::vector<PointRecord>* out);

/// Every `stride`-th point of `cloud` (stride the smallest that leaves at most `max_points`),
/// with its error from `errors` (per point or empty). Writes the stride if asked.
std::vector<PointRecord> DecimatedRecords(const cloud::PointCloud& cloud,
                                          const std::vector<float>& errors,
                                          size_t max_points,
                                          size_t* stride = nullptr);

/// One image's stripe as the page draws it.
struct ImageProfile {
  int image{0}, frame{0}, camera{0};  ///< Which image (index in its session or the live view).
  int first_row{0}, last_row{0};      ///< The rows rendered (the window of interest).
  std::vector<float> rows;            ///< Extracted subpixel row per column; NaN where none.
  std::vector<float> truth_rows;      ///< True row per column (NaN: no crossing); may be empty.
  std::vector<int> truth_flags;       ///< cloud::TruthFlag code per column, -1 without one.
  /// {image, frame, camera, first_row, last_row, rows, truth_rows, truth_flags}, NaN as null.
  nlohmann::json ToJson() const;
};

/// The page's form of a freshly extracted profile and its truth (empty without ground truth).
ImageProfile ProfileOf(const image_proc::StripeProfile& profile,
                       const std::vector<std::vector<cloud::TruthCrossing>>& truth);

/// The page's form of a profile read back from profiles.csv.
ImageProfile ProfileOf(const cloud::StoredProfile& stored);

/// The render (or sensor image) in `file` as an 8-bit grey PNG for display: rows
/// [first_row, last_row] (clamped), the square root of each pixel relative to the brightest, so
/// that the stripe and the faint light beside it both show. Throws Error naming the file.
std::vector<uint8_t> DisplayPng(const std::filesystem::path& file, int first_row, int last_row);

/// RFC 4648 base64 of `bytes`.
std::string Base64(std::string_view bytes);

/// JSON text made safe inside an HTML <script> element: every '<' written as \u003c (the same
/// string to a JSON parser; the HTML parser then never sees "</script" or "<!--").
std::string ScriptSafeJson(std::string json);

/// JavaScript source made safe inside a <script> element: "</script" written as "<\/script".
/// Throws Error if the source holds "<!--", which no escape can make safe outside a string.
std::string ScriptSafeJs(std::string js);

}  // namespace povscan::web
