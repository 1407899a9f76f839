#include "cloud/stripe_score.h"

#include <algorithm>
#include <cmath>

#include "cloud/triangulation.h"
#include "core/error.h"

namespace povscan::cloud {

void StripeScore::Add(const StripeScore& o) {
  truth_valid += o.truth_valid;
  detected += o.detected;
  false_detections += o.false_detections;
  missed += o.missed;
  err_px.insert(err_px.end(), o.err_px.begin(), o.err_px.end());
  err_mm.insert(err_mm.end(), o.err_mm.begin(), o.err_mm.end());
}

double StripeScore::BiasPx() const {
  double sum = 0;
  for (double e : err_px) sum += e;
  return err_px.empty() ? 0 : sum / err_px.size();
}

double StripeScore::RmsPx() const {
  double sq = 0;
  for (double e : err_px) sq += e * e;
  return err_px.empty() ? 0 : std::sqrt(sq / err_px.size());
}

double StripeScore::P99Px() const {
  if (err_px.empty()) return 0;
  std::vector<double> a;
  for (double e : err_px) a.push_back(std::abs(e));
  std::sort(a.begin(), a.end());
  return a[std::min(a.size() - 1, static_cast<size_t>(std::ceil(0.99 * a.size())) - 1)];
}

double StripeScore::RmsMm() const {
  double sq = 0;
  for (double e : err_mm) sq += e * e;
  return err_mm.empty() ? 0 : std::sqrt(sq / err_mm.size());
}

double StripeScore::FalseRate() const {
  return detected ? static_cast<double>(false_detections) / detected : 0;
}

double StripeScore::DropoutRate() const {
  return truth_valid ? static_cast<double>(missed) / truth_valid : 0;
}

StripeFigures FiguresOf(const StripeScore& score) {
  StripeFigures f;
  f.samples = score.err_px.size();
  f.bias_px = score.BiasPx();
  f.rms_px = score.RmsPx();
  f.p99_px = score.P99Px();
  f.false_rate = score.FalseRate();
  f.dropout_rate = score.DropoutRate();
  f.rms_mm = score.RmsMm();
  return f;
}

StripeScore ScoreStripe(const image_proc::StripeProfile& profile,
                        const std::vector<std::vector<TruthCrossing>>& truth,
                        const Probe& probe,
                        int cam,
                        const StripeScoreParams& p) {
  POVSCAN_THROW_UNLESS(profile.size() == truth.size(),
                       "stripe score",
                       "profile has ",
                       profile.size(),
                       " columns, the truth ",
                       truth.size());
  POVSCAN_THROW_UNLESS(p.average_px >= 1, "stripe score", "average_px must be >= 1");
  const int last = p.last_column < 0 ? static_cast<int>(profile.size()) - 1 : p.last_column;
  StripeScore s;
  // Per column: the detected and the true row.
  struct Pair {
    int u;
    double est, truth;
  };
  std::vector<Pair> pairs;
  for (int u = std::max(0, p.first_column); u <= last && u < static_cast<int>(profile.size());
       ++u) {
    const TruthCrossing* t = nullptr;
    for (const auto& x : truth[u])
      if (x.flag == TruthFlag::kValid) t = &x;
    if (t) ++s.truth_valid;
    if (!profile[u].valid) {
      s.missed += t != nullptr;
      continue;
    }
    ++s.detected;
    if (!t || std::abs(profile[u].v - t->v) > p.match_px) {
      ++s.false_detections;
      continue;
    }
    pairs.push_back({u, profile[u].v, t->v});
  }
  // Average over blocks of average_px columns by a straight-line fit (O'Gorman's averaging). The
  // least-squares line through the block passes through its centroid, so its value at the centre
  // column is the mean of the estimates.
  const size_t L = static_cast<size_t>(p.average_px);
  for (size_t b = 0; b + L <= pairs.size(); b += L) {
    double su = 0, sv = 0, st = 0;
    for (size_t i = b; i < b + L; ++i) {
      su += pairs[i].u;
      sv += pairs[i].est;
      st += pairs[i].truth;
    }
    const double uc = su / L, v_fit = sv / L, v_true = st / L;
    s.err_px.push_back(v_fit - v_true);
    const auto p_est = TriangulatePixel(probe, cam, uc, v_fit);
    const auto p_true = TriangulatePixel(probe, cam, uc, v_true);
    if (p_est && p_true) s.err_mm.push_back((*p_est - *p_true).norm());
  }
  return s;
}

}  // namespace povscan::cloud
