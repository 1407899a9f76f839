#pragma once
// Catching SIGINT and SIGTERM while long work runs, so that it can stop cleanly (kill its
// children, cancel its cluster jobs, keep what is finished) instead of dying mid-write.

namespace povscan {

/// While alive, SIGINT and SIGTERM set a flag instead of ending the process (the previous
/// handlers come back on destruction). A SIGINT ignored by whoever started povscan stays ignored.
/// The handler is installed without SA_RESTART: a blocking read returns EINTR.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal received since construction, or 0.
  static int Received();
};

}  // namespace povscan
