#pragma once
// A toolpath: the tool tip's straight moves, rapid or at a feed rate, as the G-code will state
// them. Coordinates are rounded as the program prints them (0.0001 mm), z upwards so that rounding
// never cuts deeper than the path that was computed; the simulation and the rs274 check use these
// exact values.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "machining/cam_params.h"

namespace povscan::machining {

/// One straight move of the tool tip to `p` (world frame, mm).
struct Move {
  bool rapid{false};  ///< G0 (true) or G1 at `feed`.
  Eigen::Vector3d p{0, 0, 0};
  double feed{0};  ///< mm/min for G1 moves.
};

/// Decimals of every coordinate in the programs (rs274 prints four).
inline constexpr double kNgcResolution = 1e-4;

/// The toolpath of one operation, for one tool.
struct Toolpath {
  std::string name;         ///< "roughing" or "finishing".
  Tool tool;                ///< The cutter.
  double spindle_speed{0};  ///< rpm.
  double safe_z{0};         ///< The retract plane, mm.
  std::vector<Move> moves;  ///< In order; the first is a rapid at safe_z.

  /// Appends a rapid / feed move with the coordinates rounded (z up to the next 0.0001 mm).
  void Rapid(const Eigen::Vector3d& p);
  void Feed(const Eigen::Vector3d& p, double feed);
  /// Rapid up to safe_z above the last position (nothing if already there).
  void Retract();
  /// Rapid to (x, y) at safe_z, rapid down to `approach_z`, then plunge at `plunge` to `p`.
  void Enter(const Eigen::Vector3d& p, double approach_z, double plunge);
  /// Feeds through the points p (XY) at tip heights z, keeping the fewest of them such that the
  /// straight moves pass within [z, z + 0.0001 mm] at every point left out (never below one).
  void FeedAlong(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& z, double feed);
  /// Length of the rapid / feed moves, mm (from the first move's position).
  double RapidLength() const;
  double FeedLength() const;
};

/// The indices of (t, z) to keep so that the polyline through them lies within [z, z + tol] at
/// every point (t: distance along the path, increasing): a cone of admissible slopes from each
/// kept point, O(n).
std::vector<size_t> ThinAbove(const std::vector<double>& t,
                              const std::vector<double>& z,
                              double tol);

/// Rounds v to kNgcResolution (up when `up`).
double RoundNgc(double v, bool up = false);

}  // namespace povscan::machining
