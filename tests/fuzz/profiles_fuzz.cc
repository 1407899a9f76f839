// libFuzzer target for the profiles file that `povscan score --profiles` reads from anyone's
// extractor (dataset/score.h): any bytes end in one profile per image or povscan::Error; what
// parses has one sample per column, every valid row finite and inside its image.
//
// Built with clang by tests/fuzz/run.sh; with gcc the same function replays the corpus
// (tests/fuzz/corpus/profiles/) under ctest.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "core/error.h"
#include "dataset/score.h"

namespace {

// Three images of a small dataset, of different sizes (the reader checks against each).
std::vector<povscan::dataset::ImageEntry> Images() {
  std::vector<povscan::dataset::ImageEntry> images(3);
  const int sizes[3][2] = {{96, 128}, {96, 128}, {40, 20}};
  for (int i = 0; i < 3; ++i) {
    images[i].image = i;
    images[i].frame = i / 2;
    images[i].camera = i % 2;
    images[i].width = sizes[i][0];
    images[i].height = sizes[i][1];
    images[i].last_row = sizes[i][1] - 1;
  }
  return images;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan;
  static const std::vector<dataset::ImageEntry> images = Images();
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto profiles = dataset::ParseProfileFile(in, "fuzz.csv", images);
    if (profiles.size() != images.size()) std::abort();
    for (size_t i = 0; i < images.size(); ++i) {
      if (profiles[i].size() != static_cast<size_t>(images[i].width)) std::abort();
      for (const auto& s : profiles[i])
        if (s.valid && !(std::isfinite(s.v) && s.v >= -0.5 && s.v <= images[i].height - 0.5))
          std::abort();
    }
  } catch (const Error&) {
  }
  return 0;
}
