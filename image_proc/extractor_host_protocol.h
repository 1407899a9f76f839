#pragma once
// The messages between povscan and a plug-in's host process (internal to image_proc; the
// plug-ins' own ABI is povscan_extractor_abi.h). One SOCK_SEQPACKET socket pair carries fixed-size
// messages; the pixels and the results travel in a shared-memory file (memfd) laid out by
// ShmLayout. The host's argv: HOST SOCKET_FD SHM_FD PLUGIN_PATH.

#include <cstddef>
#include <cstdint>

#include "image_proc/povscan_extractor_abi.h"

namespace povscan::image_proc::host {

/// Why a host could not offer the plug-in (Hello::status).
enum HelloStatus : int32_t {
  kReady = 0,           ///< Loaded, entry found, version matches.
  kLoadFailed = 1,      ///< dlopen failed (message: dlerror()).
  kNoEntry = 2,         ///< The library has no povscan_extractor_entry.
  kNullDescriptor = 3,  ///< The entry returned NULL, or a descriptor without extract.
  kWrongVersion = 4,    ///< Hello::abi_version is not POVSCAN_EXTRACTOR_ABI_VERSION.
};

constexpr size_t kMessageChars = 400;  ///< Room for a message (dlerror, a plug-in's error).

/// Host -> povscan, once after start.
struct Hello {
  int32_t status{kReady};
  uint32_t abi_version{0};
  char message[kMessageChars]{};
};

/// povscan -> host, per image: the band is in shared memory (ShmLayout).
struct Request {
  povscan_extractor_params params{};
  int32_t width{0}, height{0}, first_row{0}, last_row{0};
  uint64_t shm_bytes{0};  ///< The shared file's size now (the host remaps when it grew).
};

/// Host -> povscan, per image.
struct Reply {
  int32_t status{0};  ///< The plug-in's return value (0 = success).
  char message[kMessageChars]{};
};

/// Where the band and the results sit in the shared file.
struct ShmLayout {
  size_t pixels{0}, row{0}, confidence{0}, valid{0}, bytes{0};
  ShmLayout(int32_t width, int32_t rows) {
    const size_t w = static_cast<size_t>(width);
    row = (static_cast<size_t>(rows) * w * sizeof(float) + 7) / 8 * 8;
    confidence = row + w * sizeof(double);
    valid = confidence + w * sizeof(double);
    bytes = valid + w;
  }
};

}  // namespace povscan::image_proc::host
