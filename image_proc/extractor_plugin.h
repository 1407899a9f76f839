#pragma once
// Stripe-extractor plug-ins (docs/plugins.md): a user's shared library behind the C ABI of
// image_proc/povscan_extractor_abi.h. Each plug-in runs in host processes of its own
// (povscan_extractor_host, image_proc/extractor_host_main.cc): the image band goes to the host
// through shared memory, the result comes back the same way, and povscan checks every value before
// it uses it. A plug-in that cannot be loaded, has another ABI version, crashes, hangs, fails or
// returns a non-finite or out-of-band row stops the job with an Error naming the plug-in (and the
// image), never a corrupted cloud or a dead povscan.

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "image_proc/stripe_extractor.h"

namespace povscan::image_proc {

/// One loaded plug-in and its pool of host processes, one per concurrent caller.
class ExtractorPlugin {
 public:
  /// Starts a host for the library at `path` (absolute) and checks that it loads, exports
  /// povscan_extractor_entry and carries this ABI version; throws Error("plug-in PATH", ...).
  explicit ExtractorPlugin(std::filesystem::path path);
  ~ExtractorPlugin();
  ExtractorPlugin(const ExtractorPlugin&) = delete;
  ExtractorPlugin& operator=(const ExtractorPlugin&) = delete;

  /// The stripe of `image` (CV_32FC1) within rows [first_row, last_row], checked column by column.
  /// Thread-safe: concurrent calls run in different hosts. Throws Error naming the plug-in and
  /// `image_name`; a host that crashed or timed out is discarded.
  StripeProfile Extract(const cv::Mat& image,
                        const ExtractorParams& params,
                        int first_row,
                        int last_row,
                        const std::string& image_name) const;

  /// The library's path.
  const std::filesystem::path& path() const { return path_; }

  class Host;  ///< One host process (defined in extractor_plugin.cc).

 private:
  std::unique_ptr<Host> Acquire() const;
  void Release(std::unique_ptr<Host> host) const;

  std::filesystem::path path_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<Host>> idle_;
};

/// The plug-in at `path` (absolute), loaded once per process and kept until exit, so that every
/// image of a job shares its hosts. Throws Error as the constructor does (and again on later
/// calls for a library that failed).
const ExtractorPlugin& LoadPlugin(const std::filesystem::path& path);

/// The host executable: $POVSCAN_EXTRACTOR_HOST if set, else the one built with povscan.
std::filesystem::path ExtractorHostPath();

}  // namespace povscan::image_proc
