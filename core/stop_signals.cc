#include "core/stop_signals.h"

#include <atomic>
#include <csignal>

namespace povscan {
namespace {
std::atomic<int> g_received{0};
struct sigaction g_old_int, g_old_term;
void OnStopSignal(int sig) { g_received.store(sig); }
}  // namespace

StopSignals::StopSignals() {
  g_received.store(0);
  struct sigaction sa {};
  sa.sa_handler = OnStopSignal;
  sigemptyset(&sa.sa_mask);
  // A SIGINT ignored by whoever started povscan (a background job without job control, nohup)
  // stays ignored.
  sigaction(SIGINT, nullptr, &g_old_int);
  if (g_old_int.sa_handler != SIG_IGN) sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, &g_old_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int StopSignals::Received() { return g_received.load(); }

}  // namespace povscan
