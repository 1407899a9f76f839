#pragma once
// The step block of examples/step_block.yaml for planner tests: its workpiece and the scan over
// it (region and standoff), so that each test does not redefine them.

#include "core/scene.h"
#include "robot/scan_path.h"

namespace povscan::test {

/// The step block: a 40 mm wall at x = -20 facing -x over a floor strip x in [-30, -20].
inline Workpiece StepBlock() {
  Workpiece w;
  w.parts.push_back(BoxSolid{{-60, -40, 0}, {60, 40, 10}});
  w.parts.push_back(BoxSolid{{-20, -40, 10}, {60, 40, 50}});
  return w;
}

/// The example's scan region over the step block at a 150 mm standoff, other settings default.
inline robot::ScanParams StepBlockScan() {
  robot::ScanParams s;
  s.region_min = {-30, -40};
  s.region_max = {60, 40};
  s.standoff_mm = 150;
  return s;
}

}  // namespace povscan::test
