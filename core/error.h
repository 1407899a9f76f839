#pragma once
// The one error type of povscan: bad input is reported by throwing povscan::Error, which carries
// where the bad value came from (file:line, a YAML key, a command-line flag) and what was wrong.
// Errors are caught only in main() and in tests.

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace povscan {

/// An error caused by input: `source` says where (e.g. "scene.yaml:12 key scan.speed"), `what()`
/// gives "source: message".
class Error : public std::runtime_error {
 public:
  /// Builds the error from the place the offending value came from and a message naming it.
  Error(std::string source, const std::string& message)
      : std::runtime_error(source.empty() ? message : source + ": " + message),
        source_(std::move(source)),
        message_(message) {}

  /// Where the offending value came from; empty when unknown.
  const std::string& source() const { return source_; }
  /// The message without the source prefix.
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string message_;
};

/// A run stopped by SIGINT or SIGTERM. Everything finished before it stays valid, so the same
/// command resumes. main() exits with 128 + signal() (130 for Ctrl-C, 143 for SIGTERM).
class Interrupted : public Error {
 public:
  /// `signal` is the signal number that stopped the run.
  Interrupted(int signal, const std::string& message) : Error("", message), signal_(signal) {}
  /// The signal that stopped the run.
  int signal() const { return signal_; }
  /// The exit status that says so: 128 + signal.
  int ExitStatus() const { return 128 + signal_; }

 private:
  int signal_;
};

/// Formats any streamable values into one string: Str("x = ", 3) -> "x = 3".
template <typename... Args>
std::string Str(const Args&... args) {
  std::ostringstream os;
  os.precision(10);
  (os << ... << args);
  return os.str();
}

/// Parses the whole of `text` as a number; false (and *out untouched) if any of it is not. A value
/// too small for a double's normal range gives the denormal (or zero) strtod rounds it to; one
/// too large gives infinity (callers refuse non-finite values by name).
inline bool ParseNumber(const std::string& text, double* out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);  // ERANGE (underflow, overflow) is kept
  if (end != text.c_str() + text.size()) return false;
  *out = v;
  return true;
}

}  // namespace povscan

/// Throws povscan::Error(source, message) unless `condition` holds. Never compiled out.
#define POVSCAN_THROW_UNLESS(condition, source, ...)                                 \
  do {                                                                               \
    if (!(condition)) throw ::povscan::Error((source), ::povscan::Str(__VA_ARGS__)); \
  } while (0)
