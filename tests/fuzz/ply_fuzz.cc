// libFuzzer target for the PLY readers: any bytes end in a cloud or povscan::Error, both in
// povscan's strict reader (cloud/ply_io.h, reconstruct and resume) and in the reader of anyone's
// PLY (cloud/ply_points.h, `povscan score`); what parses is finite and no larger than the bytes.
//
// Built with clang by tests/fuzz/run.sh; with gcc the same function replays the corpus
// (tests/fuzz/corpus/ply/) under ctest.

#include <cstdint>
#include <cstdlib>
#include <string>

#include "cloud/ply_io.h"
#include "cloud/ply_points.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const cloud::PointCloud c = cloud::ParsePly(bytes, "fuzz.ply");
    // The reader never holds more points than the bytes can carry (16 bytes each at least).
    if (c.size() * 16 > size) std::abort();
    for (const auto& q : c)
      if (!q.p_W.allFinite() || !std::isfinite(q.row) || !std::isfinite(q.intensity)) std::abort();
  } catch (const Error&) {
  }
  try {
    // Three coordinates of at least one byte (binary) or two characters (ascii) each.
    const auto points = cloud::ParsePlyPoints(bytes, "fuzz.ply");
    if (points.size() * 3 > size) std::abort();
    for (const auto& p : points)
      if (!p.allFinite()) std::abort();
  } catch (const Error&) {
  }
  return 0;
}
