#include "web/page_data.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::web {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

PointRecord Record(const cloud::CloudPoint& q, float error, uint32_t frame_offset) {
  return {static_cast<float>(q.p_W.x()),
          static_cast<float>(q.p_W.y()),
          static_cast<float>(q.p_W.z()),
          error,
          q.frame + frame_offset,
          q.camera};
}
}  // namespace

void AppendRecords(const cloud::PointCloud& points,
                   const std::vector<double>& errors,
                   uint32_t frame_offset,
                   std::vector<PointRecord>* out) {
  const bool have = errors.size() == points.size();
  for (size_t i = 0; i < points.size(); ++i)
    out->push_back(Record(points[i], have ? static_cast<float>(errors[i]) : kNaN, frame_offset));
}

std::vector<PointRecord> DecimatedRecords(const cloud::PointCloud& cloud,
                                          const std::vector<float>& errors,
                                          size_t max_points,
                                          size_t* stride) {
  const size_t k =
      std::max<size_t>(1, (cloud.size() + max_points - 1) / std::max<size_t>(1, max_points));
  const bool have = errors.size() == cloud.size();
  std::vector<PointRecord> out;
  out.reserve(cloud.size() / k + 1);
  for (size_t i = 0; i < cloud.size(); i += k)
    out.push_back(Record(cloud[i], have ? errors[i] : kNaN, 0));
  if (stride) *stride = k;
  return out;
}

nlohmann::json ImageProfile::ToJson() const {
  return {{"image", image},
          {"frame", frame},
          {"camera", camera},
          {"first_row", first_row},
          {"last_row", last_row},
          {"rows", rows},
          {"truth_rows", truth_rows},
          {"truth_flags", truth_flags}};
}

ImageProfile ProfileOf(const image_proc::StripeProfile& profile,
                       const std::vector<std::vector<cloud::TruthCrossing>>& truth) {
  ImageProfile p;
  p.rows.reserve(profile.size());
  for (const auto& s : profile) p.rows.push_back(s.valid ? static_cast<float>(s.v) : kNaN);
  if (truth.size() == profile.size())
    for (size_t u = 0; u < profile.size(); ++u) {
      const cloud::TruthCrossing* t = cloud::SeenCrossing(truth[u], profile[u]);
      p.truth_rows.push_back(t ? static_cast<float>(t->v) : kNaN);
      p.truth_flags.push_back(t ? static_cast<int>(t->flag) : -1);
    }
  return p;
}

ImageProfile ProfileOf(const cloud::StoredProfile& s) {
  ImageProfile p;
  p.frame = s.frame;
  p.camera = s.camera;
  for (const auto& x : s.samples) p.rows.push_back(x.valid ? static_cast<float>(x.v) : kNaN);
  const bool any_truth =
      std::any_of(s.truth_flag.begin(), s.truth_flag.end(), [](int f) { return f >= 0; });
  if (any_truth) {
    p.truth_rows = s.truth_row;
    p.truth_flags = s.truth_flag;
  }
  return p;
}

std::vector<uint8_t> DisplayPng(const std::filesystem::path& file, int first_row, int last_row) {
  const cv::Mat raw = image_proc::ReadImageFile(file);
  POVSCAN_THROW_UNLESS(!raw.empty(), file.string(), "image missing or unreadable");
  POVSCAN_THROW_UNLESS(raw.channels() == 1, file.string(), "not a single-channel image");
  const int r0 = std::clamp(first_row, 0, raw.rows - 1);
  const int r1 = std::clamp(last_row, r0, raw.rows - 1);
  cv::Mat f;
  raw.rowRange(r0, r1 + 1).convertTo(f, CV_32F);
  double hi = 0;
  cv::minMaxLoc(f, nullptr, &hi);
  if (hi > 0) f /= hi;
  cv::sqrt(cv::max(f, 0.0), f);
  cv::Mat out;
  f.convertTo(out, CV_8U, 255.0);
  return image_proc::EncodeImage(".png", out, file.string());
}

std::string Base64(std::string_view in) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    for (int s : {18, 12, 6, 0}) out.push_back(kAlphabet[(v >> s) & 63]);
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const uint32_t v = (uint8_t(in[i]) << 16) | (two ? uint8_t(in[i + 1]) << 8 : 0);
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(two ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string ScriptSafeJson(std::string json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  return out;
}

std::string ScriptSafeJs(std::string js) {
  POVSCAN_THROW_UNLESS(
      js.find("<!--") == std::string::npos, "inlined script", "holds '<!--'; cannot inline it");
  for (size_t at = 0; (at = js.find("</", at)) != std::string::npos; at += 3) {
    std::string tag = js.substr(at + 2, 6);
    std::transform(
        tag.begin(), tag.end(), tag.begin(), [](unsigned char c) { return std::tolower(c); });
    if (tag == "script") js.replace(at, 2, "<\\/");
  }
  return js;
}

}  // namespace povscan::web
