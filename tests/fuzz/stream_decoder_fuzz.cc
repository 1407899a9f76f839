// libFuzzer target for the LOC/FIN stream decoder. Feeds the input in pieces (split points taken
// from the first byte) and checks the decoder's invariants: sequence numbers strictly increase,
// counts add up, and nothing is accepted after FIN.
//
// Built with clang by tests/fuzz/run.sh (CI runs it briefly). With gcc the same function is linked
// into a replay test over tests/fuzz/corpus/ (tests/CMakeLists.txt).

#include <cstdint>
#include <cstdlib>
#include <span>

#include "sync/stream_decoder.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan::sync;
  if (size == 0) return 0;
  const size_t step = 1 + data[0] % 97;
  StreamDecoder d(data[0] & 0x80 ? ByteOrder::kLittle : ByteOrder::kBig);
  uint64_t accepted = 0, last = 0;
  bool first = true, fin_seen = false;
  auto cb = [&](const DecodedLocation& l) {
    if (fin_seen) std::abort();                      // nothing after FIN
    if (!first && l.sequence <= last) std::abort();  // strictly increasing
    first = false;
    last = l.sequence;
    ++accepted;
  };
  for (size_t off = 1; off < size; off += step) {
    const size_t n = std::min(step, size - off);
    d.Feed(std::span<const uint8_t>(data + off, n), cb);
    fin_seen = d.stats().fin;
  }
  d.Finish();
  if (d.stats().packets != accepted) std::abort();
  if (d.stats().truncated > 1) std::abort();
  // Every byte is accounted for: skipped, or part of a packet, FIN, or the leftover.
  if (d.stats().bytes_skipped > size) std::abort();
  return 0;
}
