#pragma once
// Gives each laser frame a pose from the latched locations: linear interpolation in position and
// SLERP in orientation between the two latches around the frame's exposure-middle time, after a
// configurable latency correction. A frame outside the latched span, or whose bracketing latches
// straddle a gap in the sequence or are too far apart in time, is flagged, never invented.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/yaml_reader.h"

namespace povscan::sync {

/// One latched location as the server wrote it.
struct LatchedSample {
  uint64_t sequence{0};  ///< Unwrapped packet index.
  double time_s{0};      ///< Controller timestamp.
  RigidTransform X;      ///< The location.
};

/// Reads a latching-server CSV (header `index,timestamp_s,x_mm,...`); errors name file and line.
std::vector<LatchedSample> ReadLatchCsv(const std::filesystem::path& file);

/// How frames get poses.
struct InterpolationParams {
  /// false: no interpolation; the frame takes the first latch stamped later than its time minus
  /// timer_resolution_s: the one its own pulse triggered (unless that pulse was missed), allowing
  /// for the timer rounding the stamp down. Error = speed x latch delay.
  bool interpolate{true};
  double timer_resolution_s{0.001};  ///< The controller timer's resolution (V+: 1 ms).
  double latency_s{0};     ///< Added to each timestamp before matching (known latch delay).
  double max_gap_s{0.05};  ///< Bracketing latches further apart than this flag the frame.
};

/// Loads `sync.interpolation` parameters.
InterpolationParams LoadInterpolationParams(const YamlNode& node);

/// A frame's pose, or why it has none.
struct FramePose {
  bool ok{false};
  RigidTransform X{RigidTransform::Identity()};
  std::string flag;  ///< "before_span", "after_span", "gap", "too_far_apart" when !ok.
};

/// The latched track of one scan.
class PoseTrack {
 public:
  /// Sorts `samples` by time (they normally arrive sorted).
  explicit PoseTrack(std::vector<LatchedSample> samples);
  /// The pose at frame time t.
  FramePose At(double t, const InterpolationParams& params) const;
  /// The samples.
  const std::vector<LatchedSample>& samples() const { return samples_; }

 private:
  std::vector<LatchedSample> samples_;
};

/// Interpolates between two poses: position linear, orientation SLERP, s in [0, 1].
RigidTransform Interpolate(const RigidTransform& a, const RigidTransform& b, double s);

}  // namespace povscan::sync
