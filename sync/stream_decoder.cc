#include "sync/stream_decoder.h"

#include <algorithm>

namespace povscan::sync {
namespace {

// 0: no signature can start here; 1: a prefix of one (need more bytes); 2: "LOC"; 3: "FIN".
int Signature(const uint8_t* p, size_t n) {
  static const uint8_t loc[3] = {'L', 'O', 'C'}, fin[3] = {'F', 'I', 'N'};
  const size_t m = std::min<size_t>(n, 3);
  const bool is_loc = std::equal(p, p + m, loc), is_fin = std::equal(p, p + m, fin);
  if (!is_loc && !is_fin) return 0;
  if (m < 3) return 1;
  return is_loc ? 2 : 3;
}

}  // namespace

void StreamDecoder::Accept(const LocPacket& p, const Callback& cb) {
  uint64_t seq = p.index;
  if (have_last_) {
    const uint16_t last_index = static_cast<uint16_t>(last_seq_ & 0xFFFF);
    const uint16_t delta = static_cast<uint16_t>(p.index - last_index);
    if (delta == 0 || delta >= 0x8000) {  // the same packet again, or one from the past
      ++stats_.duplicates;
      return;
    }
    seq = last_seq_ + delta;
    if (delta > 1) stats_.gaps.emplace_back(last_seq_ + 1, seq - 1);
  } else if (seq > 0) {
    stats_.gaps.emplace_back(0, seq - 1);  // indices are zero-based: the start was lost
  }
  have_last_ = true;
  last_seq_ = seq;
  ++stats_.packets;
  if (cb) cb(DecodedLocation{seq, p});
}

void StreamDecoder::Feed(std::span<const uint8_t> bytes, const Callback& cb) {
  if (stats_.fin) return;  // everything after FIN is ignored
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  size_t pos = 0;
  while (pos < buf_.size()) {
    const uint8_t* p = buf_.data() + pos;
    const size_t n = buf_.size() - pos;
    const int sig = Signature(p, n);
    if (sig == 0) {
      ++stats_.bytes_skipped;
      ++pos;
      continue;
    }
    if (sig == 1) break;  // wait for more bytes
    if (sig == 3) {
      stats_.fin = true;
      buf_.clear();
      return;
    }
    if (n < kPacketSize) break;
    const LocPacket packet =
        DecodeLoc(std::span<const uint8_t, kPacketSize>(p, kPacketSize), order_);
    pos += kPacketSize;
    if (!IsFinite(packet)) {
      ++stats_.non_finite;
      continue;
    }
    Accept(packet, cb);
  }
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos));
}

void StreamDecoder::Finish() {
  if (stats_.fin) return;
  if (!buf_.empty()) {
    if (Signature(buf_.data(), buf_.size()) == 2 || buf_.size() < 3)
      stats_.truncated = 1;
    else
      stats_.bytes_skipped += buf_.size();
  }
  buf_.clear();
}

}  // namespace povscan::sync
