// libFuzzer target for probe files (core/probe.h): any YAML text ends in a probe or
// povscan::Error; a probe that loads has a field of view, line widths and row windows that can be
// computed without a crash, a non-finite value or an exception other than povscan::Error.
//
// Built with clang by tests/fuzz/run.sh; with gcc the same function replays the corpus
// (tests/fuzz/corpus/probe/) under ctest.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/probe.h"
#include "planner/fov_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan;
  try {
    const Probe p = LoadProbe(
        LoadYamlString(std::string(reinterpret_cast<const char*>(data), size), "fuzz_probe.yaml"));
    if (p.cameras.size() != 2 || !(p.near_mm < p.far_mm)) std::abort();
    for (int cam = 0; cam < 2; ++cam) {
      const FieldOfView f = ComputeFieldOfView(p, cam);
      if (!std::isfinite(f.near_mm) || !std::isfinite(f.far_mm)) std::abort();
      const auto rows = p.RowWindow(cam, p.near_mm, p.far_mm, 12);
      if (rows[0] < 0 || rows[1] >= p.cameras[cam].height || rows[0] > rows[1]) std::abort();
    }
    (void)LineWidthAt(p, 0.5 * (p.near_mm + p.far_mm));
    (void)p.timing.MaxFrameRate(p.cameras[0].height);
    (void)planner::MakeFovTrapezoid(p);
  } catch (const Error&) {
  }
  return 0;
}
