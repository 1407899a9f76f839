#pragma once
// A simulated Adept V+ controller (paper, section 2). The probe pulses a digital input at the
// middle of every frame's exposure; a high-priority task, save_locations(), latches the robot's
// location into a ring buffer, and a lower-priority task sends the buffer over TCP as LOC packets,
// then FIN. Time is simulated; `time_scale` paces it against the wall clock.
//
// Latching modes (the paper's three ways of monitoring an input):
//  - interrupt: a high-speed input (1001-1004, INT.EVENT/WAIT.EVENT): each pulse is latched after a
//    random delay of at most interrupt_max_delay_ms;
//  - react: REACT/REACTI: inputs are checked once per major cycle (16 ms); a rising edge since the
//    last check triggers one latch at that check (several edges in one cycle give one latch);
//  - sig: polling SIG once per major cycle: a latch when the input is high at a check and was low
//  at
//    the previous one, so a pulse shorter than the cycle is usually missed.
// Every latch is stamped with the V+ timer, whose resolution is timer_resolution_ms (1 ms).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/yaml_reader.h"
#include "sync/loc_packet.h"

namespace povscan::sync {

/// How save_locations() notices the probe's pulse.
enum class LatchMode { kInterrupt, kReact, kSig };

/// Names: interrupt, react, sig.
const EnumNames<LatchMode>& LatchModeNames();
/// "interrupt" | "react" | "sig".
std::string LatchModeName(LatchMode mode);
/// Parses a mode name; throws Error(source, ...) listing the valid ones.
LatchMode ParseLatchMode(const std::string& name, const std::string& source);

/// Controller settings.
struct ControllerParams {
  LatchMode mode{LatchMode::kInterrupt};  ///< How pulses are detected.
  double cycle_ms{16};                    ///< V+ major cycle (react and sig).
  double interrupt_max_delay_ms{1};       ///< Worst-case high-speed interrupt latency.
  double timer_resolution_ms{1};          ///< V+ timer resolution applied to timestamps.
  double pulse_ms{1};                     ///< Width of the probe's trigger pulse.
  double time_scale{0};                   ///< 1 = real time, 10 = ten times faster; 0 = no pacing.
  size_t ring_capacity{4096};             ///< Locations the buffer holds.
  ByteOrder order{ByteOrder::kBig};       ///< Wire byte order.
  bool padded_fin{true};  ///< Pad FIN with zeros to 61 bytes (else send bare "FIN").
  uint64_t seed{1};       ///< Seeds the interrupt delays and the cycle phase.
};

/// Loads `sync.controller` parameters from YAML.
ControllerParams LoadControllerParams(const YamlNode& node);

/// One latched location before it is sent.
struct Latch {
  double true_time_s{0};  ///< When the location was read.
  double timestamp_s{0};  ///< V+ timer value sent (quantised).
  RigidTransform X;       ///< The location.
};

/// Computes which triggers are latched, when, and with which location (no threads, no sockets).
/// `pose_at(t)` is the tool's pose at time t; `triggers` the probe's pulse times, ascending.
std::vector<Latch> ComputeLatches(const std::function<RigidTransform(double)>& pose_at,
                                  const std::vector<double>& triggers,
                                  const ControllerParams& p);

/// What a controller run did.
struct ControllerStats {
  size_t triggers{0};   ///< Pulses the probe sent.
  size_t latched{0};    ///< Locations save_locations() latched.
  size_t overflows{0};  ///< Locations dropped because the ring buffer was full.
  size_t sent{0};       ///< LOC packets written to the socket.
};

/// Runs producer and consumer threads and sends everything to host:port, then FIN.
/// Throws Error if the connection cannot be made.
ControllerStats RunController(const std::function<RigidTransform(double)>& pose_at,
                              const std::vector<double>& triggers,
                              const ControllerParams& p,
                              const std::string& host,
                              int port);

}  // namespace povscan::sync
