#include "image_proc/stripe_extractor.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/system_reason.h"
#include "image_proc/extractor_plugin.h"

namespace povscan::image_proc {

const std::vector<ExtractorMethod>& AllMethods() {
  static const std::vector<ExtractorMethod> all = {ExtractorMethod::kPeak,
                                                   ExtractorMethod::kCentreOfGravity,
                                                   ExtractorMethod::kParabola,
                                                   ExtractorMethod::kGaussian3,
                                                   ExtractorMethod::kBlaisRioux,
                                                   ExtractorMethod::kSteger,
                                                   ExtractorMethod::kOGorman};
  return all;
}

const EnumNames<ExtractorMethod>& MethodNames() {
  static const EnumNames<ExtractorMethod> names = {{"peak", ExtractorMethod::kPeak},
                                                   {"cog", ExtractorMethod::kCentreOfGravity},
                                                   {"parabola", ExtractorMethod::kParabola},
                                                   {"gaussian", ExtractorMethod::kGaussian3},
                                                   {"blais_rioux", ExtractorMethod::kBlaisRioux},
                                                   {"steger", ExtractorMethod::kSteger},
                                                   {"ogorman", ExtractorMethod::kOGorman},
                                                   {"plugin", ExtractorMethod::kPlugin}};
  return names;
}

std::string MethodName(ExtractorMethod m) { return NameOf(MethodNames(), m); }

ExtractorMethod ParseMethod(const std::string& name, const std::string& source) {
  ExtractorMethod m{};
  if (!ParseName(MethodNames(), name, &m))
    throw Error(source, Str("unknown extractor '", name, "'; expected ", ListNames(MethodNames())));
  return m;
}

ExtractorChoice ParseExtractor(const std::string& text,
                               const std::string& source,
                               const std::filesystem::path& base_dir) {
  static const std::string kPrefix = "plugin:";
  ExtractorChoice c;
  if (text.rfind(kPrefix, 0) != 0) {
    c.method = ParseMethod(text, source);
    POVSCAN_THROW_UNLESS(c.method != ExtractorMethod::kPlugin,
                         source,
                         "extractor 'plugin' needs its library: plugin:PATH.so");
    return c;
  }
  std::filesystem::path lib = text.substr(kPrefix.size());
  POVSCAN_THROW_UNLESS(
      !lib.empty(), source, "extractor 'plugin:' needs its library: plugin:PATH.so");
  if (lib.is_relative()) lib = base_dir.empty() ? std::filesystem::absolute(lib) : base_dir / lib;
  c.method = ExtractorMethod::kPlugin;
  c.plugin = lib.lexically_normal().string();
  std::error_code ec;
  POVSCAN_THROW_UNLESS(std::filesystem::is_regular_file(c.plugin, ec),
                       source,
                       "plug-in ",
                       c.plugin,
                       ": no such file",
                       SystemReason(ec));
  LoadPlugin(c.plugin);  // refuses a library that does not load or has another ABI version
  return c;
}

std::string ExtractorName(ExtractorMethod m, const std::string& plugin) {
  if (m != ExtractorMethod::kPlugin) return MethodName(m);
  std::string stem = std::filesystem::path(plugin).filename().string();
  stem = stem.substr(0, stem.find('.'));
  if (stem.rfind("lib", 0) == 0 && stem.size() > 3) stem = stem.substr(3);
  return "plugin:" + stem;
}

std::string ExtractorName(const ExtractorChoice& c) { return ExtractorName(c.method, c.plugin); }

ExtractorParams LoadExtractorParams(const YamlNode& node) {
  ExtractorParams p;
  YamlMap m(node);
  if (auto n = m.Maybe("method")) {
    p.method = ParseMethod(n->AsString(), n->Source());
    if (p.method == ExtractorMethod::kPlugin && !node.Child("plugin").Defined())
      throw Error(n->Source(), "method 'plugin' needs the key 'plugin: PATH.so'");
  }
  if (auto n = m.Maybe("plugin")) {
    POVSCAN_THROW_UNLESS(!node.Child("method").Defined() || p.method == ExtractorMethod::kPlugin,
                         n->Source(),
                         "a plug-in and method '",
                         MethodName(p.method),
                         "' are both given; drop one");
    const ExtractorChoice c = ParseExtractor("plugin:" + n->AsPath().string(), n->Source());
    p.method = c.method;
    p.plugin = c.plugin;
  }
  m.Get("plugin_timeout_s", &p.plugin_timeout_s, {0, 86400, false, true});
  m.Get("min_peak", &p.min_peak, {0, 1, false, true});
  if (auto n = m.Maybe("background")) {
    if (n->IsScalar() && n->AsString() == "auto") {
      p.background = -1;
    } else {
      p.background = n->AsDouble();
      CheckRange(*n, p.background, Between(0, 1));
    }
  }
  m.Get("window_px", &p.window_px, Between(1, 256));
  m.Get("cog_threshold", &p.cog_threshold, {0, 1, true, false});
  m.Get("edge_level", &p.edge_level, {0, 1, false, false});
  m.Get("min_flank_ratio", &p.min_flank_ratio, {0, 1, true, false});
  m.Get("steger_sigma_px", &p.steger_sigma_px, {0.3, 10, true, true});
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

bool Parabola(const float* x, int n, int k, double* v) {
  if (k <= 0 || k >= n - 1) return false;
  const double a = x[k - 1], b = x[k], c = x[k + 1];
  const double den = a - 2 * b + c;
  if (den >= 0) return false;
  *v = k + 0.5 * (a - c) / den;
  return true;
}

// Blais & Rioux 1986: g(i) = x(i-2) + x(i-1) - x(i+1) - x(i+2) is negative before the peak and
// positive after it; the peak is the zero crossing, interpolated linearly.
bool BlaisRioux(const float* x, int n, int k, double* v) {
  auto g = [&](int i) { return double(x[i - 2]) + x[i - 1] - x[i + 1] - x[i + 2]; };
  if (k < 3 || k > n - 4) return false;
  for (int i : {k - 1, k}) {
    const double g0 = g(i), g1 = g(i + 1);
    if (g0 <= 0 && g1 > 0) {
      *v = i + g0 / (g0 - g1);
      return true;
    }
  }
  return false;
}

// Steger 1998 in one dimension: the offset -r'/r'' of the Gaussian-smoothed profile at the peak.
bool Steger1D(const float* x, int n, int k, double sigma, double* v) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  double r1 = 0, r2 = 0;
  for (int i = -r; i <= r; ++i) {
    const int j = k + i;
    if (j < 0 || j >= n) return false;
    const double g = std::exp(-i * i / (2 * sigma * sigma));
    // d/dk of sum_j x(j) G(k - j) = sum_i x(k + i) G'(-i), and G'(-i) = i / sigma^2 G(i).
    r1 += x[j] * (i / (sigma * sigma)) * g;
    r2 += x[j] * ((i * i) / (sigma * sigma * sigma * sigma) - 1 / (sigma * sigma)) * g;
  }
  if (r2 >= 0) return false;
  const double t = -r1 / r2;
  if (std::abs(t) > 1) return false;
  *v = k + t;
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
  if (p.background < 0) {
    // Auto: the median of 15 samples spread over the window; the stripe covers only a few.
    ExtractorParams q = p;
    float samples[15];
    for (int i = 0; i < 15; ++i) samples[i] = x[first + (last - first) * i / 14];
    std::nth_element(samples, samples + 7, samples + 15);
    q.background = samples[7];
    return ExtractLine(x, n, first, last, q);
  }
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
    case ExtractorMethod::kPeak:
      v = k;
      ok = true;
      break;
    case ExtractorMethod::kParabola:
      ok = Parabola(x, n, k, &v);
      break;
    case ExtractorMethod::kBlaisRioux:
      ok = BlaisRioux(x, n, k, &v);
      break;
    case ExtractorMethod::kSteger:
      ok = Steger1D(x, n, k, p.steger_sigma_px, &v);
      break;
    case ExtractorMethod::kCentreOfGravity:
      ok = CentreOfGravity(x, a, b, p.background, peak, p, &v);
      break;
    case ExtractorMethod::kGaussian3:
      ok = Gaussian3(x, n, k, p.background, &v);
      break;
    case ExtractorMethod::kOGorman:
      ok = OGorman(x, a, b, k, p.background, peak, p, &v);
      break;
    case ExtractorMethod::kPlugin:  // a plug-in sees whole bands (ExtractStripe), not lines
      break;
  }
  if (!ok) return s;
  s.v = v;
  s.valid = true;
  s.quality = std::clamp(peak, 0.0, 1.0);
  return s;
}

namespace {

// Steger 1998 in two dimensions, at the peak pixel of each column that the 1D pass found: Gaussian
// derivatives give the gradient g and Hessian H; the line normal n is H's eigenvector of largest
// |eigenvalue|, the centre lies at offset t = -(g . n) / (n' H n) along it, and the stripe's row at
// column u follows along the tangent.
void StegerRefine2D(const cv::Mat& img, double sigma, StripeProfile* profile) {
  const int r = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> g0(2 * r + 1), g1(2 * r + 1), g2(2 * r + 1);
  for (int i = -r; i <= r; ++i) {
    const double g = std::exp(-i * i / (2 * sigma * sigma));
    g0[i + r] = g;
    g1[i + r] = i / (sigma * sigma) * g;  // G'(-i): the kernel is correlated with the image
    g2[i + r] = (i * i / (sigma * sigma) - 1) / (sigma * sigma) * g;
  }
  // The centre estimate at pixel (u, k): false if H there is not a bright line's.
  auto at = [&](int u, int k, double* t_n, double* nx_out, double* ny_out) {
    if (u - r < 0 || u + r >= img.cols || k - r < 0 || k + r >= img.rows) return false;
    double rx = 0, ry = 0, rxx = 0, rxy = 0, ryy = 0;
    for (int i = -r; i <= r; ++i) {  // rows (y)
      const float* row = img.ptr<float>(k + i);
      for (int j = -r; j <= r; ++j) {  // columns (x)
        const double x = row[u + j];
        rx += x * g1[j + r] * g0[i + r];
        ry += x * g0[j + r] * g1[i + r];
        rxx += x * g2[j + r] * g0[i + r];
        ryy += x * g0[j + r] * g2[i + r];
        rxy += x * g1[j + r] * g1[i + r];
      }
    }
    // Eigen-decomposition of the symmetric 2x2 Hessian.
    const double tr = rxx + ryy, det = rxx * ryy - rxy * rxy;
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l1 = 0.5 * tr + disc, l2 = 0.5 * tr - disc;
    const double lambda = std::abs(l1) > std::abs(l2) ? l1 : l2;
    if (lambda >= 0) return false;  // not a bright line
    double nx = rxy, ny = lambda - rxx;
    if (std::abs(nx) + std::abs(ny) < 1e-12) nx = 0, ny = 1;
    const double norm = std::hypot(nx, ny);
    nx /= norm;
    ny /= norm;
    if (std::abs(nx) > 0.99) return false;  // a line along the column: no single row
    *t_n = -(rx * nx + ry * ny) / (rxx * nx * nx + 2 * rxy * nx * ny + ryy * ny * ny);
    *nx_out = nx;
    *ny_out = ny;
    return true;
  };
  for (int u = 0; u < img.cols; ++u) {
    StripeSample& s = (*profile)[u];
    if (!s.valid) continue;
    // Steger accepts the pixel whose own centre estimate falls inside it: try the peak pixel,
    // then the neighbour the estimate points to.
    int k = static_cast<int>(std::lround(s.v));
    double t = 0, nx = 0, ny = 1;
    bool ok = at(u, k, &t, &nx, &ny);
    if (ok && (std::abs(t * nx) > 0.5 || std::abs(t * ny) > 0.5)) {
      const int k2 = k + (t * ny > 0 ? 1 : -1);
      double t2 = 0, nx2 = 0, ny2 = 1;
      if (at(u, k2, &t2, &nx2, &ny2) && std::abs(t2 * ny2) <= std::abs(t * ny)) {
        k = k2, t = t2, nx = nx2, ny = ny2;
      }
      // Near a pixel boundary both neighbours' second-order estimates can overshoot it slightly:
      // accept the better one within 0.6 px.
      ok = std::abs(t * nx) <= 0.6 && std::abs(t * ny) <= 0.6;
    }
    if (!ok) {
      s.valid = false;
      continue;
    }
    const double px = u + t * nx, py = k + t * ny;
    // Along the tangent (-ny, nx) back to column u.
    s.v = py + (u - px) * (nx / -ny);
  }
}

}  // namespace

StripeProfile ExtractStripe(const cv::Mat& image,
                            const ExtractorParams& params,
                            int first_row,
                            int last_row,
                            const std::string& image_name) {
  POVSCAN_THROW_UNLESS(image.type() == CV_32FC1, "ExtractStripe", "expected a CV_32FC1 image");
  if (params.method == ExtractorMethod::kPlugin)
    return LoadPlugin(params.plugin).Extract(image, params, first_row, last_row, image_name);
  if (last_row < 0) last_row = image.rows - 1;
  first_row = std::max(0, first_row);
  last_row = std::min(last_row, image.rows - 1);
  const int W = image.cols;
  StripeProfile profile(W);
  if (last_row - first_row < 2) return profile;
  // 1. Each column's peak row, in one row-major sweep (cache friendly, vectorisable).
  std::vector<float> best(image.ptr<float>(first_row), image.ptr<float>(first_row) + W);
  std::vector<int> arg(W, first_row);
  for (int r = first_row + 1; r <= last_row; ++r) {
    const float* row = image.ptr<float>(r);
    for (int u = 0; u < W; ++u)
      if (row[u] > best[u]) {
        best[u] = row[u];
        arg[u] = r;
      }
  }
  // 2. Each method on a short contiguous copy of the column around its peak.
  const int reach =
      std::max(params.window_px, static_cast<int>(std::ceil(3 * params.steger_sigma_px))) + 4;
  std::vector<float> buf(2 * reach + 1);
  for (int u = 0; u < W; ++u) {
    ExtractorParams q = params;
    if (params.background < 0) {  // auto background from the whole window, as ExtractLine does
      float samples[15];
      for (int i = 0; i < 15; ++i)
        samples[i] = image.at<float>(first_row + (last_row - first_row) * i / 14, u);
      std::nth_element(samples, samples + 7, samples + 15);
      q.background = samples[7];
    }
    const int a = std::max(first_row, arg[u] - reach), b = std::min(last_row, arg[u] + reach);
    for (int r = a; r <= b; ++r) buf[r - a] = image.at<float>(r, u);
    StripeSample smp = ExtractLine(buf.data(), b - a + 1, 0, b - a, q);
    smp.v += a;
    profile[u] = smp;
  }
  if (params.method == ExtractorMethod::kSteger)
    StegerRefine2D(image, params.steger_sigma_px, &profile);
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
