#pragma once
// The default probe, examples/probes/paper_probe.yaml, for tests.

#include "core/probe.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::test {

/// Loads examples/probes/paper_probe.yaml.
inline Probe PaperProbe() {
  return LoadProbe(LoadYamlFile(SourceDir() / "examples/probes/paper_probe.yaml"));
}

}  // namespace povscan::test
