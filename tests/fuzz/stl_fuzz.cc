// libFuzzer target for the STL reader (core/stl_io.h): any bytes end in a mesh or povscan::Error.
// A mesh that parses is bounded, welded, and ray-cast once (the ground truth's use of it).
//
// Built with clang by tests/fuzz/run.sh; with gcc the same function replays the corpus
// (tests/fuzz/corpus/stl/) under ctest.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "core/ray_caster.h"
#include "core/stl_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace povscan;
  MeshSolid mesh;
  try {
    mesh = ParseStl(std::string(reinterpret_cast<const char*>(data), size), "fuzz.stl");
  } catch (const Error&) {
    return 0;
  }
  if (mesh.triangles.empty()) std::abort();  // refused, never returned empty
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || t[k] >= static_cast<int>(mesh.vertices.size())) std::abort();
  for (const auto& v : mesh.vertices)
    if (!v.allFinite()) std::abort();
  Workpiece w;
  w.parts.push_back(mesh);
  const auto box = w.Bounds();
  try {
    // A mesh beyond the +-1 km world is refused (core/scene.h): Embree's BVH asserts on it.
    const RayCaster caster(w);
    const Eigen::Vector3d c = box.center();
    (void)caster.Cast(Eigen::Vector3d(c.x(), c.y(), box.max().z() + 1), Eigen::Vector3d(0, 0, -1));
  } catch (const Error&) {
  }
  return 0;
}
