#include "cloud/rejection.h"

#include <cmath>
#include <limits>

namespace povscan::cloud {

RobustParams LoadRobustParams(const YamlNode& node) {
  RobustParams p;
  if (node.IsScalar()) {  // robust: true | false
    p.enabled = node.AsBool();
    return p;
  }
  YamlMap m(node);
  m.Get("enabled", &p.enabled);
  if (auto q = m.Maybe("quality")) p.quality = image_proc::LoadStripeQualityParams(*q);
  if (auto t = m.Maybe("two_camera")) p.two_camera = LoadTwoCameraParams(*t);
  if (auto f = m.Maybe("free_space")) p.free_space = LoadFreeSpaceParams(*f);
  m.Get("write_rejected", &p.write_rejected);
  m.Finish();
  return p;
}

bool IsOutlier(double error, double threshold) {
  return std::isnan(error) || std::abs(error) > threshold;
}

void RejectionStats::AddRejected(image_proc::RejectReason reason,
                                 double error,
                                 bool judged_by_truth,
                                 double threshold) {
  const int i = static_cast<int>(reason);
  ++rejected[i];
  if (!judged_by_truth) return;
  ++judged;
  if (IsOutlier(error, threshold)) ++right[i];
}

void RejectionStats::AddKept(double error, double threshold) {
  ++kept;
  if (IsOutlier(error, threshold)) ++kept_outliers;
}

void RejectionStats::Add(const RejectionStats& o) {
  for (int i = 0; i < image_proc::kRejectReasons; ++i) {
    rejected[i] += o.rejected[i];
    right[i] += o.right[i];
  }
  judged += o.judged;
  kept += o.kept;
  kept_outliers += o.kept_outliers;
  reselected += o.reselected;
}

size_t RejectionStats::Rejected() const {
  size_t n = 0;
  for (size_t r : rejected) n += r;
  return n;
}

size_t RejectionStats::Right() const {
  size_t n = 0;
  for (size_t r : right) n += r;
  return n;
}

double RejectionStats::Precision() const {
  return judged ? static_cast<double>(Right()) / judged : std::numeric_limits<double>::quiet_NaN();
}

double RejectionStats::Recall() const {
  const size_t outliers = Right() + kept_outliers;
  return outliers ? static_cast<double>(Right()) / outliers
                  : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace povscan::cloud
