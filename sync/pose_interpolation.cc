#include "sync/pose_interpolation.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/csv.h"
#include "core/error.h"

namespace povscan::sync {

std::vector<LatchedSample> ReadLatchCsv(const std::filesystem::path& file) {
  std::vector<LatchedSample> out;
  for (const CsvRow& r : ReadCsv(file, "index,timestamp_s,", 8))
    out.push_back(
        {static_cast<uint64_t>(r.Number(0)),
         r.Number(1),
         ToTransform(
             {r.Number(2), r.Number(3), r.Number(4), r.Number(5), r.Number(6), r.Number(7)})});
  return out;
}

InterpolationParams LoadInterpolationParams(const YamlNode& node) {
  InterpolationParams p;
  YamlMap m(node);
  m.Get("interpolate", &p.interpolate);
  m.Get("latency_s", &p.latency_s);
  m.Get("max_gap_s", &p.max_gap_s, Positive());
  m.Get("timer_resolution_s", &p.timer_resolution_s, NonNegative());
  m.Finish();
  return p;
}

PoseTrack::PoseTrack(std::vector<LatchedSample> samples) : samples_(std::move(samples)) {
  std::stable_sort(samples_.begin(), samples_.end(), [](const auto& a, const auto& b) {
    return a.time_s < b.time_s;
  });
}

RigidTransform Interpolate(const RigidTransform& a, const RigidTransform& b, double s) {
  RigidTransform X = RigidTransform::Identity();
  X.translation() = (1 - s) * a.translation() + s * b.translation();
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  X.linear() = qa.slerp(s, qb).toRotationMatrix();
  return X;
}

FramePose PoseTrack::At(double t, const InterpolationParams& p) const {
  FramePose f;
  // Latch k was taken at samples_[k].time_s + latency_s.
  auto time_of = [&](size_t k) { return samples_[k].time_s + p.latency_s; };
  auto first_after = [&](double tt) {  // index of the first sample with time_of > tt
    return static_cast<size_t>(std::upper_bound(samples_.begin(),
                                                samples_.end(),
                                                tt,
                                                [&](double x, const LatchedSample& s) {
                                                  return x < s.time_s + p.latency_s;
                                                }) -
                               samples_.begin());
  };
  if (!p.interpolate) {
    const size_t k = first_after(t - p.timer_resolution_s);
    if (k == samples_.size()) {
      f.flag = "after_span";
    } else if (time_of(k) - t > p.max_gap_s) {
      f.flag = k == 0 ? "before_span" : "too_far_apart";
    } else {
      f.ok = true;
      f.X = samples_[k].X;
    }
    return f;
  }
  const size_t hi = first_after(t);
  if (hi == 0) {
    f.flag = "before_span";
    return f;
  }
  const size_t lo = hi - 1;
  if (hi == samples_.size()) {
    if (t == time_of(lo)) {
      f.ok = true;
      f.X = samples_[lo].X;
    } else {
      f.flag = "after_span";
    }
    return f;
  }
  if (samples_[hi].sequence != samples_[lo].sequence + 1) {
    f.flag = "gap";
    return f;
  }
  const double dt = time_of(hi) - time_of(lo);
  if (dt > p.max_gap_s) {
    f.flag = "too_far_apart";
    return f;
  }
  f.ok = true;
  f.X =
      dt > 0 ? Interpolate(samples_[lo].X, samples_[hi].X, (t - time_of(lo)) / dt) : samples_[lo].X;
  return f;
}

}  // namespace povscan::sync
