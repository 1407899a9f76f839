#pragma once
// Runs the paper's synchronisation chain on loopback for a planned scan: the latching server, the
// simulated V+ controller following the scan path and firing at every frame, and the pose
// interpolation that gives each frame its pose.

#include <filesystem>
#include <vector>

#include "robot/scan_path.h"
#include "sync/controller_sim.h"
#include "sync/latching_server.h"
#include "sync/pose_interpolation.h"

namespace povscan::pipeline {

/// What one run of the chain produced.
struct LatchRun {
  sync::ControllerStats controller;          ///< Triggers, latches, overflows, packets sent.
  sync::SessionSummary session;              ///< What the server received.
  std::vector<sync::LatchedSample> samples;  ///< The latched track, read back from the CSV.
};

/// Starts a LatchingServer on 127.0.0.1 (any free port), runs the controller along `plan` with a
/// trigger at every frame, and waits for the session to end. The server writes `csv`.
LatchRun RunLatching(const robot::ScanPlan& plan,
                     const sync::ControllerParams& controller,
                     const std::filesystem::path& csv);

/// The pose of every frame of `plan` from the latched track.
std::vector<sync::FramePose> FramePoses(const robot::ScanPlan& plan,
                                        const LatchRun& run,
                                        const sync::InterpolationParams& params);

/// `povscan controller-sim`: the simulated V+ controller follows `plan`, latching at every frame,
/// and sends LOC/FIN packets to the latching server at host:port.
sync::ControllerStats RunControllerSim(const robot::ScanPlan& plan,
                                       const sync::ControllerParams& controller,
                                       const std::string& host,
                                       int port);

}  // namespace povscan::pipeline
