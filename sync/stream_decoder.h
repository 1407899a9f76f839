#pragma once
// Incremental decoder of a LOC/FIN byte stream, however TCP splits it. Rebuilds the full sequence
// number from the 16-bit index, drops duplicates, records gaps, resynchronises on the next "LOC"
// after garbage, refuses non-finite values, and ignores everything after FIN.

#include <cstdint>
#include <functional>
#include <span>
#include <utility>
#include <vector>

#include "sync/loc_packet.h"

namespace povscan::sync {

/// One accepted location with its rebuilt sequence number.
struct DecodedLocation {
  uint64_t sequence{0};  ///< Unwrapped index: 0, 1, ..., 65535, 65536, ...
  LocPacket packet;
};

/// What a stream held.
struct StreamStats {
  uint64_t packets{0};        ///< Accepted (unique, finite) locations.
  uint64_t duplicates{0};     ///< Repeated or stale indices, dropped.
  uint64_t non_finite{0};     ///< Packets refused for a NaN or infinite value.
  uint64_t bytes_skipped{0};  ///< Bytes discarded while resynchronising on "LOC".
  uint64_t truncated{0};      ///< A packet cut off by the end of the stream (0 or 1).
  bool fin{false};            ///< FIN arrived.
  /// Missing sequence numbers as inclusive ranges [first, last].
  std::vector<std::pair<uint64_t, uint64_t>> gaps;
};

/// Decodes one connection's stream.
class StreamDecoder {
 public:
  /// Called for every accepted location, in stream order.
  using Callback = std::function<void(const DecodedLocation&)>;

  /// A decoder for `order`-encoded packets.
  explicit StreamDecoder(ByteOrder order = ByteOrder::kBig) : order_(order) {}

  /// Consumes the next bytes of the stream.
  void Feed(std::span<const uint8_t> bytes, const Callback& on_location);
  /// Marks the end of the stream: a partial packet left over counts as truncated.
  void Finish();
  /// The counters so far.
  const StreamStats& stats() const { return stats_; }

 private:
  void Accept(const LocPacket& p, const Callback& cb);
  ByteOrder order_;
  std::vector<uint8_t> buf_;
  StreamStats stats_;
  bool have_last_{false};
  uint64_t last_seq_{0};
};

}  // namespace povscan::sync
