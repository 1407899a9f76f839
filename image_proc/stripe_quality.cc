#include "image_proc/stripe_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace povscan::image_proc {

const char* RejectReasonName(RejectReason r) {
  switch (r) {
    case RejectReason::kKept:
      return "kept";
    case RejectReason::kFlank:
      return "flank";
    case RejectReason::kContrast:
      return "contrast";
    case RejectReason::kWidth:
      return "width";
    case RejectReason::kSymmetry:
      return "symmetry";
    case RejectReason::kSaturation:
      return "saturation";
    case RejectReason::kNotSelected:
      return "not_selected";
    case RejectReason::kSegmentEnd:
      return "segment_end";
    case RejectReason::kTwoCamera:
      return "two_camera";
    case RejectReason::kLaserShadow:
      return "laser_shadow";
    case RejectReason::kShoulder:
      return "shoulder";
    case RejectReason::kFreeSpace:
      return "free_space";
    case RejectReason::kForeshortened:
      return "foreshortened";
  }
  return "?";
}

StripeQualityParams LoadStripeQualityParams(const YamlNode& node) {
  StripeQualityParams q;
  YamlMap m(node);
  m.Get("min_snr", &q.min_snr, NonNegative());
  m.Get("min_sigma_px", &q.min_sigma_px, NonNegative());
  m.Get("max_sigma_px", &q.max_sigma_px, {0, 256, false, true});
  m.Get("max_asymmetry", &q.max_asymmetry, {0, 1, false, true});
  m.Get("saturation_level", &q.saturation_level, {0, 1, false, true});
  m.Get("max_saturated_px", &q.max_saturated_px, Between(0, 256));
  m.Get("max_candidates", &q.max_candidates, Between(1, 16));
  m.Get("continuity_px", &q.continuity_px, {0, 256, false, true});
  m.Get("min_end_ratio", &q.min_end_ratio, Between(0, 1));
  m.Get("max_shoulder", &q.max_shoulder, Between(0, 1));
  m.Get("max_foreshortening", &q.max_foreshortening, Between(0, 100));
  m.Finish();
  POVSCAN_THROW_UNLESS(q.max_foreshortening == 0 || q.max_foreshortening >= 1,
                       node.Child("max_foreshortening").Source(),
                       "value ",
                       q.max_foreshortening,
                       " must be 0 (off) or at least 1: below 1 it refuses stripes as wide as a "
                       "face-on surface's");
  POVSCAN_THROW_UNLESS(q.min_sigma_px < q.max_sigma_px,
                       node.Source(),
                       "min_sigma_px ",
                       q.min_sigma_px,
                       " must be below max_sigma_px ",
                       q.max_sigma_px);
  return q;
}

namespace {

// Where the line crosses `level` walking from peak sample k in direction `step` (-1 or +1),
// interpolated linearly between the two samples that straddle it; NaN if it never does.
double HalfCrossing(const float* x, int n, int k, int step, double level) {
  int i = k;
  while (i + step >= 0 && i + step < n && x[i + step] >= level) i += step;
  const int j = i + step;
  if (j < 0 || j >= n) return std::numeric_limits<double>::quiet_NaN();
  return i + step * (x[i] - level) / (x[i] - x[j]);
}

// The vertex of the parabola through the peak sample and its neighbours (k on a plateau's edge).
double PeakVertex(const float* x, int n, int k) {
  if (k <= 0 || k >= n - 1) return k;
  const double a = x[k - 1], b = x[k], c = x[k + 1], den = a - 2 * b + c;
  if (den >= 0) return k;
  return k + std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
}

// True if, walking from peak k in direction `step` up to `reach` samples, the light rises again
// above its lowest point so far by more than `rise`: a second maximum, another stripe resolved
// from this one (a ghost beside it), whose light is no shoulder of this one.
bool SecondMaximum(const float* x, int n, int k, int step, int reach, double rise) {
  double lowest = x[k];
  for (int d = 1; d <= reach; ++d) {
    const int i = k + step * d;
    if (i < 0 || i >= n) return false;
    lowest = std::min(lowest, static_cast<double>(x[i]));
    if (x[i] - lowest > rise) return true;
  }
  return false;
}

// The largest excess of the samples max(2, 2 s) to max(3, 3 s) rows either side of peak k over
// the Gaussian of height h above bg, centre c and sigma s, as a fraction of h; a side with a
// second maximum within two samples beyond them does not count.
double Shoulder(
    const float* x, int n, int k, double bg, double h, double c, double s, double rise) {
  const int lo = std::max(2, static_cast<int>(std::ceil(2 * s)));
  const int hi = std::max(3, static_cast<int>(std::ceil(3 * s)));
  double worst = 0;
  for (int step : {-1, 1}) {
    if (SecondMaximum(x, n, k, step, hi + 2, rise)) continue;
    for (int d = lo; d <= hi; ++d) {
      const int i = k + step * d;
      if (i < 0 || i >= n) continue;
      const double g = h * std::exp(-(i - c) * (i - c) / (2 * s * s));
      worst = std::max(worst, (x[i] - bg - g) / h);
    }
  }
  return worst;
}

}  // namespace

StripeMeasures MeasureStripe(
    const float* x, int n, int k, double bg, double noise, const StripeQualityParams& q) {
  StripeMeasures m;
  m.background = bg;
  m.noise = noise;
  const double height = x[k] - bg;
  m.snr = noise > 0 ? height / noise : std::numeric_limits<double>::infinity();
  for (int i = k; i >= 0 && x[i] >= q.saturation_level; --i) ++m.saturated;
  for (int i = k + 1; i < n && x[i] >= q.saturation_level; ++i) ++m.saturated;
  const double half = bg + 0.5 * height;
  const double left = HalfCrossing(x, n, k, -1, half), right = HalfCrossing(x, n, k, +1, half);
  if (std::isnan(left) || std::isnan(right)) return m;  // sigma 0: no width
  m.sigma_px = (right - left) / 2.3548;                 // FWHM = 2 sqrt(2 ln 2) sigma
  m.half_centre_px = 0.5 * (left + right);
  if (m.saturated == 0) {
    const double c = PeakVertex(x, n, k);
    const double l = c - left, r = right - c;
    m.asymmetry = l + r > 0 ? std::abs(r - l) / (l + r) : 1;
    if (height > 0 && m.sigma_px > 0)
      m.shoulder = Shoulder(x,
                            n,
                            k,
                            bg,
                            height,
                            m.half_centre_px,
                            m.sigma_px,
                            std::max(q.max_shoulder * height, 4 * noise));
    return m;
  }
  // A clipped top: its centre is the plateau's midpoint, known to half a sample either way, so
  // the half widths may differ by up to a sample (1 px of |r - l|) before it counts.
  int first = k, last = k;
  while (first > 0 && x[first - 1] >= q.saturation_level) --first;
  while (last + 1 < n && x[last + 1] >= q.saturation_level) ++last;
  const double c = 0.5 * (first + last);
  const double l = c - left, r = right - c;
  m.asymmetry = l + r > 0 ? std::max(0.0, std::abs(r - l) - 1.0) / (l + r) : 1;
  return m;
}

RejectReason JudgeStripe(const StripeMeasures& m, const StripeQualityParams& q) {
  if (m.saturated > q.max_saturated_px) return RejectReason::kSaturation;
  if (m.snr < q.min_snr) return RejectReason::kContrast;
  if (m.sigma_px < q.min_sigma_px || m.sigma_px > q.max_sigma_px) return RejectReason::kWidth;
  if (m.asymmetry > q.max_asymmetry) return RejectReason::kSymmetry;
  if (q.max_shoulder > 0 && m.shoulder > std::max(q.max_shoulder, 4 / m.snr))
    return RejectReason::kShoulder;
  if (q.max_foreshortening > 0 && m.foreshortening > q.max_foreshortening)
    return RejectReason::kForeshortened;
  return RejectReason::kKept;
}

namespace {

// The background and its noise sigma in one column line: the median of 15 samples spread over
// it (the stripe covers only a few) and 1.4826 x their median absolute deviation.
void BackgroundOf(const float* x, int n, const ExtractorParams& p, double* bg, double* noise) {
  float s[15];
  for (int i = 0; i < 15; ++i) s[i] = x[(n - 1) * i / 14];
  std::nth_element(s, s + 7, s + 15);
  const double median = s[7];
  *bg = p.background < 0 ? median : p.background;
  for (float& v : s) v = std::abs(v - static_cast<float>(median));
  std::nth_element(s, s + 7, s + 15);
  *noise = 1.4826 * s[7];
}

// The candidates' peak samples: local maxima at least min_peak above the background, brightest
// first, each at least 2 window_px from a brighter one, at most q.max_candidates.
std::vector<int> CandidatePeaks(
    const float* x, int n, double bg, const ExtractorParams& p, const StripeQualityParams& q) {
  std::vector<int> maxima;
  for (int i = 1; i + 1 < n; ++i)
    if (x[i] > x[i - 1] && x[i] >= x[i + 1] && x[i] - bg >= p.min_peak) maxima.push_back(i);
  std::stable_sort(maxima.begin(), maxima.end(), [&](int a, int b) { return x[a] > x[b]; });
  std::vector<int> peaks;
  for (int k : maxima) {
    if (static_cast<int>(peaks.size()) >= q.max_candidates) break;
    const bool apart = std::all_of(
        peaks.begin(), peaks.end(), [&](int j) { return std::abs(j - k) >= 2 * p.window_px; });
    if (apart) peaks.push_back(k);
  }
  return peaks;
}

// A clipped candidate that passed its checks takes the midpoint of its half-maximum crossings as
// its row: every method's fit assumes the peak's shape, which the clipping flattened (a
// three-point fit is up to 0.45 px off with two clipped samples); the crossings lie on the
// unclipped flanks, and their midpoint is a symmetric profile's centre (within 0.03 px for a
// sheet of sigma 1.6 px under linear interpolation, 0.1 px at 0.8 px; docs/robust.md).
void RecentreClipped(StripeCandidate* c) {
  if (c->measures.saturated > 0 && c->reason == RejectReason::kKept &&
      std::isfinite(c->measures.half_centre_px))
    c->sample.v = c->measures.half_centre_px;
}

// The candidates of one column line, located by p.method (not kSteger or kPlugin).
std::vector<StripeCandidate> LineCandidates(const float* x,
                                            int n,
                                            const ExtractorParams& p,
                                            const StripeQualityParams& q) {
  std::vector<StripeCandidate> out;
  if (n < 3) return out;
  double bg = 0, noise = 0;
  BackgroundOf(x, n, p, &bg, &noise);
  ExtractorParams fixed = p;
  fixed.background = bg;
  for (int k : CandidatePeaks(x, n, bg, p, q)) {
    StripeCandidate c;
    c.measures = MeasureStripe(x, n, k, bg, noise, q);
    const double flank = p.min_flank_ratio * (x[k] - bg);
    if (x[k - 1] - bg < flank || x[k + 1] - bg < flank) {
      c.sample.v = k;
      c.sample.peak = x[k];
      c.reason = RejectReason::kFlank;
      out.push_back(c);
      continue;
    }
    c.sample = ExtractLine(x, n, k - p.window_px, k + p.window_px, fixed);
    if (!c.sample.valid || c.sample.peak != x[k]) continue;  // the method found no stripe here
    c.reason = JudgeStripe(c.measures, q);
    RecentreClipped(&c);
    out.push_back(c);
  }
  return out;
}

// Measures the foreshortening of a candidate kept so far in column u, at its row, and judges it
// again: the face-on sigma over its own less the blur.
void Foreshorten(int u,
                 const StripeWidthReference& w,
                 const StripeQualityParams& q,
                 StripeCandidate* c) {
  if (c->reason != RejectReason::kKept || !(c->measures.sigma_px > 0)) return;
  const cv::Mat& f = w.face_on_sigma_px;
  const int v = std::clamp(static_cast<int>(std::lround(c->sample.v)), 0, f.rows - 1);
  const double face_on = f.at<float>(v, u);
  if (!std::isfinite(face_on)) return;
  const double own_sq = c->measures.sigma_px * c->measures.sigma_px - w.blur_px * w.blur_px;
  c->measures.foreshortening =
      own_sq > 0 ? face_on / std::sqrt(own_sq) : std::numeric_limits<double>::infinity();
  c->reason = JudgeStripe(c->measures, q);
}

}  // namespace

CandidateImage ExtractCandidates(const cv::Mat& image,
                                 const ExtractorParams& params,
                                 const StripeQualityParams& q,
                                 int first_row,
                                 int last_row,
                                 const std::string& image_name,
                                 const StripeWidthReference* width) {
  POVSCAN_THROW_UNLESS(image.type() == CV_32FC1, "ExtractCandidates", "expected a CV_32FC1 image");
  POVSCAN_THROW_UNLESS(!width || (width->face_on_sigma_px.size() == image.size() &&
                                  width->face_on_sigma_px.type() == CV_32FC1),
                       image_name,
                       "the stripe width reference is not the image's size");
  if (last_row < 0) last_row = image.rows - 1;
  first_row = std::max(0, first_row);
  last_row = std::min(last_row, image.rows - 1);
  CandidateImage out(image.cols);
  const int n = last_row - first_row + 1;
  if (n < 3) return out;
  const bool single =
      params.method == ExtractorMethod::kSteger || params.method == ExtractorMethod::kPlugin;
  StripeProfile located;  // Steger's 2D refinement and plug-ins: one row per column
  if (single) located = ExtractStripe(image, params, first_row, last_row, image_name);
  std::vector<float> line(n);
  for (int u = 0; u < image.cols; ++u) {
    for (int r = 0; r < n; ++r) line[r] = image.at<float>(first_row + r, u);
    if (!single) {
      out[u] = LineCandidates(line.data(), n, params, q);
    } else if (located[u].valid) {
      double bg = 0, noise = 0;
      BackgroundOf(line.data(), n, params, &bg, &noise);
      const int k = std::clamp(static_cast<int>(std::lround(located[u].v)) - first_row, 0, n - 1);
      StripeCandidate c;
      c.sample = located[u];
      c.sample.v -= first_row;
      c.measures = MeasureStripe(line.data(), n, k, bg, noise, q);
      c.reason = JudgeStripe(c.measures, q);
      RecentreClipped(&c);
      out[u].push_back(c);
    }
    for (auto& c : out[u]) {
      c.sample.v += first_row;
      if (width) Foreshorten(u, *width, q, &c);
    }
  }
  return out;
}

namespace {

// How many of the columns u-2 .. u+2 (not u) hold a candidate that passed within continuity_px
// of row v.
int Continuing(const CandidateImage& cands, int u, double v, const StripeQualityParams& q) {
  int count = 0;
  const int w = static_cast<int>(cands.size());
  for (int d : {-2, -1, 1, 2}) {
    if (u + d < 0 || u + d >= w) continue;
    for (const auto& c : cands[u + d])
      if (c.reason == RejectReason::kKept && std::abs(c.sample.v - v) <= q.continuity_px) {
        ++count;
        break;
      }
  }
  return count;
}

// The brightest light above the background in column u+d that continues row v: any candidate
// there, kept or rejected (the segment-end test compares light, not accepted stripes); else -1.
double ContinuingHeight(
    const CandidateImage& cands, int u, int d, double v, const StripeQualityParams& q) {
  const int j = u + d;
  if (j < 0 || j >= static_cast<int>(cands.size())) return -1;
  double best = -1;
  for (const auto& c : cands[j])
    if (std::abs(c.sample.v - v) <= q.continuity_px)
      best = std::max(best, c.sample.peak - c.measures.background);
  return best;
}

// The brightest light above the background in column u+d whose stripe is, at c's row, at least
// as bright as c's peak: by its Gaussian of sigma_px (FWHM / 2.355), h_n exp(-dv^2 / 2 s^2) >=
// h_c. c then holds nothing brighter than that stripe's tail, cut off by an edge; else -1.
double ReachingHeight(const CandidateImage& cands,
                      int u,
                      int d,
                      const StripeCandidate& c,
                      const StripeQualityParams& q) {
  const int j = u + d;
  if (j < 0 || j >= static_cast<int>(cands.size())) return -1;
  const double h = c.sample.peak - c.measures.background;
  double best = -1;
  for (const auto& n : cands[j]) {
    const double hn = n.sample.peak - n.measures.background;
    if (!(h > 0 && hn > h)) continue;
    const double reach =
        std::max(q.continuity_px, n.measures.sigma_px * std::sqrt(2 * std::log(hn / h)));
    if (std::abs(n.sample.v - c.sample.v) <= reach) best = std::max(best, hn);
  }
  return best;
}

// True if candidate `c` of column u ends a stripe segment with a peak above the background
// below min_end_ratio of the brightest light that continues it, lit over less than half its
// width:
//  - continued (within continuity_px) on one side only: the reference is the brighter of the
//    next two columns on that side (the first may be dimmed too);
//  - continued on neither side: the reference is the brightest stripe in the adjacent columns
//    that reaches c's row (ReachingHeight). This is the column where an edge cuts a face's
//    stripe off its core: only the tail is left, rows away from the stripe's centre line.
bool IsDimSegmentEnd(const CandidateImage& cands,
                     int u,
                     const StripeCandidate& c,
                     const StripeQualityParams& q) {
  const double h = c.sample.peak - c.measures.background;
  const double left = ContinuingHeight(cands, u, -1, c.sample.v, q);
  const double right = ContinuingHeight(cands, u, +1, c.sample.v, q);
  if (left >= 0 && right >= 0) return false;
  if (left < 0 && right < 0) {
    const double ref =
        std::max(ReachingHeight(cands, u, -1, c, q), ReachingHeight(cands, u, +1, c, q));
    return h < q.min_end_ratio * ref;
  }
  const int d = left >= 0 ? -1 : 1;
  const double ref =
      std::max(std::max(left, right), ContinuingHeight(cands, u, 2 * d, c.sample.v, q));
  return h < q.min_end_ratio * ref;
}

}  // namespace

StripeProfile SelectCandidates(CandidateImage* candidates, const StripeQualityParams& q) {
  CandidateImage& cands = *candidates;
  const int w = static_cast<int>(cands.size());
  std::vector<int> chosen(w, -1);
  for (int u = 0; u < w; ++u) {
    int best_count = -1;
    for (int i = 0; i < static_cast<int>(cands[u].size()); ++i) {
      const StripeCandidate& c = cands[u][i];
      if (c.reason != RejectReason::kKept) continue;
      const int count = Continuing(cands, u, c.sample.v, q);  // brightest first: ties keep it
      if (count > best_count) best_count = count, chosen[u] = i;
    }
  }
  StripeProfile profile(w);
  std::vector<int> ends;
  for (int u = 0; u < w; ++u) {
    if (chosen[u] < 0) continue;
    const StripeCandidate& c = cands[u][chosen[u]];
    if (IsDimSegmentEnd(cands, u, c, q)) ends.push_back(u);
    profile[u] = c.sample;
  }
  for (int u : ends)
    profile[u] = StripeSample{}, cands[u][chosen[u]].reason = RejectReason::kSegmentEnd;
  for (int u = 0; u < w; ++u)
    for (int i = 0; i < static_cast<int>(cands[u].size()); ++i)
      if (i != chosen[u] && cands[u][i].reason == RejectReason::kKept)
        cands[u][i].reason = RejectReason::kNotSelected;
  return profile;
}

std::vector<std::vector<StripeSample>> PassedOverCandidates(const CandidateImage& cands,
                                                            const StripeQualityParams& q) {
  std::vector<std::vector<StripeSample>> out(cands.size());
  for (size_t u = 0; u < cands.size(); ++u)
    for (const auto& c : cands[u])
      if (c.reason == RejectReason::kNotSelected &&
          !IsDimSegmentEnd(cands, static_cast<int>(u), c, q))
        out[u].push_back(c.sample);
  return out;
}

}  // namespace povscan::image_proc
