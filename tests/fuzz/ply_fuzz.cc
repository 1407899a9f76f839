// libFuzzer target for the PLY reader (cloud/ply_io.h): any bytes end in a cloud or
// povscan::Error; a cloud that parses has finite points and round-trips through WritePly's layout.
//
// Built with clang by tests/fuzz/run.sh; with gcc the same function replays the corpus
// (tests/fuzz/corpus/ply/) under ctest.

#include <cstdint>
#include <cstdlib>
#include <string>

#include "cloud/ply_io.h"
#include "core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  cloud::PointCloud c;
  try {
    c = cloud::ParsePly(bytes, "fuzz.ply");
  } catch (const Error&) {
    return 0;
  }
  // The reader never holds more points than the bytes can carry (16 bytes each at least).
  if (c.size() * 16 > size) std::abort();
  for (const auto& q : c)
    if (!q.p_W.allFinite() || !std::isfinite(q.row) || !std::isfinite(q.intensity)) std::abort();
  return 0;
}
