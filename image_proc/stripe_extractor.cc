#include "image_proc/stripe_extractor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::image_proc {

std::string MethodName(ExtractorMethod m) {
  switch (m) {
    case ExtractorMethod::kCentreOfGravity:
      return "cog";
    case ExtractorMethod::kGaussian3:
      return "gaussian";
    case ExtractorMethod::kOGorman:
      return "ogorman";
  }
  return "?";
}

ExtractorMethod ParseMethod(const std::string& name, const std::string& source) {
  for (auto m : {ExtractorMethod::kCentreOfGravity,
                 ExtractorMethod::kGaussian3,
                 ExtractorMethod::kOGorman}) {
    if (MethodName(m) == name) return m;
  }
  throw Error(source, Str("unknown extractor '", name, "'; expected cog | gaussian | ogorman"));
}

ExtractorParams LoadExtractorParams(const YamlNode& node) {
  ExtractorParams p;
  YamlMap m(node);
  if (auto n = m.Maybe("method")) p.method = ParseMethod(n->AsString(), n->Source());
  m.Get("min_peak", &p.min_peak, {0, 1, false, true});
  m.Get("background", &p.background, Between(0, 1));
  m.Get("window_px", &p.window_px, Between(1, 256));
  m.Get("cog_threshold", &p.cog_threshold, {0, 1, true, false});
  m.Get("edge_level", &p.edge_level, {0, 1, false, false});
  m.Get("min_flank_ratio", &p.min_flank_ratio, {0, 1, true, false});
  m.Finish();
  return p;
}

namespace {

// Centre of gravity of (I - T)+ over the window, T = background + cog_threshold * (peak - bg).
bool CentreOfGravity(
    const float* x, int a, int b, double bg, double peak, const ExtractorParams& p, double* v) {
  const double t = bg + p.cog_threshold * (peak - bg);
  double sw = 0, swx = 0;
  for (int i = a; i <= b; ++i) {
    const double w = x[i] - t;
    if (w <= 0) continue;
    sw += w;
    swx += w * i;
  }
  if (sw <= 0) return false;
  *v = swx / sw;
  return true;
}

// Three-point Gaussian fit: the vertex of the parabola through the logs of the peak sample and its
// neighbours (e.g. Fisher & Naidu, "A comparison of algorithms for subpixel peak detection", 1996).
bool Gaussian3(const float* x, int n, int k, double bg, double* v) {
  if (k <= 0 || k >= n - 1) return false;
  const double a = x[k - 1] - bg, b = x[k] - bg, c = x[k + 1] - bg;
  if (a <= 0 || b <= 0 || c <= 0) return false;
  const double la = std::log(a), lb = std::log(b), lc = std::log(c);
  const double den = la - 2 * lb + lc;
  if (den >= 0) return false;
  const double d = 0.5 * (la - lc) / den;
  if (std::abs(d) > 1) return false;
  *v = k + d;
  return true;
}

// O'Gorman-style dual-edge midpoint. Each flank of the stripe is treated as a straight edge
// sampled by pixel area (O'Gorman, "Subpixel precision of straight-edged shapes for registration
// and measurement", IEEE TPAMI 18(7), 1996): under area sampling a pixel's value is linear in the
// edge's position inside it, so the edge is located where the profile crosses the level
// L = bg + edge_level * (peak - bg), interpolating linearly between the two samples that straddle
// L. The stripe centre is the midpoint of the rising and the falling edge. An error in L moves
// both edges apart or together by the same amount and cancels in the midpoint.
bool OGorman(const float* x,
             int a,
             int b,
             int k,
             double bg,
             double peak,
             const ExtractorParams& p,
             double* v) {
  const double level = bg + p.edge_level * (peak - bg);
  int i = k;
  while (i > a && x[i - 1] >= level) --i;
  if (i == a) return false;  // the rising edge is outside the window
  int j = k;
  while (j < b && x[j + 1] >= level) ++j;
  if (j == b) return false;
  // Rising edge between i-1 (< L) and i (>= L); falling edge between j (>= L) and j+1 (< L).
  const double left = (i - 1) + (level - x[i - 1]) / (x[i] - x[i - 1]);
  const double right = j + (x[j] - level) / (x[j] - x[j + 1]);
  *v = 0.5 * (left + right);
  return true;
}

}  // namespace

StripeSample ExtractLine(const float* x, int n, int first, int last, const ExtractorParams& p) {
  StripeSample s;
  first = std::max(first, 0);
  last = std::min(last < 0 ? n - 1 : last, n - 1);
  if (last - first < 2) return s;
  int k = first;
  for (int i = first + 1; i <= last; ++i)
    if (x[i] > x[k]) k = i;
  const double peak = x[k];
  s.peak = peak;
  if (peak - p.background < p.min_peak) return s;
  // Truncation check: a Gaussian stripe of sigma >= 0.7 px keeps > 10% of its peak one pixel
  // away at any subpixel phase; a profile cut by an edge drops to the background there.
  if (k == 0 || k == n - 1) return s;
  const double flank = p.min_flank_ratio * (peak - p.background);
  if (x[k - 1] - p.background < flank || x[k + 1] - p.background < flank) return s;
  const int a = std::max(first, k - p.window_px), b = std::min(last, k + p.window_px);
  double v = 0;
  bool ok = false;
  switch (p.method) {
    case ExtractorMethod::kCentreOfGravity:
      ok = CentreOfGravity(x, a, b, p.background, peak, p, &v);
      break;
    case ExtractorMethod::kGaussian3:
      ok = Gaussian3(x, n, k, p.background, &v);
      break;
    case ExtractorMethod::kOGorman:
      ok = OGorman(x, a, b, k, p.background, peak, p, &v);
      break;
  }
  if (!ok) return s;
  s.v = v;
  s.valid = true;
  s.quality = std::clamp(peak, 0.0, 1.0);
  return s;
}

StripeProfile ExtractStripe(const cv::Mat& image,
                            const ExtractorParams& params,
                            int first_row,
                            int last_row) {
  POVSCAN_THROW_UNLESS(image.type() == CV_32FC1, "ExtractStripe", "expected a CV_32FC1 image");
  if (last_row < 0) last_row = image.rows - 1;
  cv::Mat columns;  // transpose: each sensor column becomes one contiguous row
  cv::transpose(image, columns);
  StripeProfile profile(image.cols);
  for (int u = 0; u < image.cols; ++u) {
    profile[u] = ExtractLine(columns.ptr<float>(u), columns.cols, first_row, last_row, params);
  }
  return profile;
}

cv::Mat ToFloatImage(const cv::Mat& image) {
  POVSCAN_THROW_UNLESS(image.channels() == 1,
                       "image",
                       "expected a single-channel image, got ",
                       image.channels(),
                       " channels");
  cv::Mat f;
  if (image.depth() == CV_16U) {
    image.convertTo(f, CV_32F, 1.0 / 65535.0);
  } else if (image.depth() == CV_8U) {
    image.convertTo(f, CV_32F, 1.0 / 255.0);
  } else if (image.depth() == CV_32F) {
    f = image;
  } else {
    throw Error("image", Str("unsupported image depth ", image.depth()));
  }
  return f;
}

}  // namespace povscan::image_proc
