#pragma once
// The system's word on a failed path check, for the messages of povscan::Error.

#include <string>
#include <system_error>

namespace povscan {

/// "" for a clear `ec` or one that says the path does not exist, else " (what the system said)":
/// appended to a failed path check's message, so that a name too long or a folder without
/// permission is not called a missing file.
inline std::string SystemReason(const std::error_code& ec) {
  if (!ec || ec == std::errc::no_such_file_or_directory || ec == std::errc::not_a_directory)
    return "";
  return " (" + ec.message() + ")";
}

}  // namespace povscan
