#include "core/stl_io.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/system_reason.h"

namespace povscan {
namespace {

struct Welder {
  std::map<std::array<float, 3>, int> index;
  MeshSolid* mesh;
  int Add(float x, float y, float z) {
    const std::array<float, 3> key{x, y, z};
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const int i = static_cast<int>(mesh->vertices.size());
    mesh->vertices.emplace_back(x, y, z);
    index.emplace(key, i);
    return i;
  }
};

bool LooksBinary(const std::string& data) {
  if (data.size() < 84) return false;
  uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  return data.size() == 84 + 50ull * n;
}

MeshSolid ReadBinary(const std::string& data, const std::string& name) {
  MeshSolid mesh;
  mesh.source = name;
  uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  Welder w{{}, &mesh};
  for (uint32_t t = 0; t < n; ++t) {
    const char* f = data.data() + 84 + 50ull * t;
    float v[12];
    std::memcpy(v, f, sizeof(v));
    for (float x : v)
      POVSCAN_THROW_UNLESS(std::isfinite(x), name, "facet ", t, " has a non-finite coordinate");
    const int a = w.Add(v[3], v[4], v[5]), b = w.Add(v[6], v[7], v[8]),
              c = w.Add(v[9], v[10], v[11]);
    if (a != b && b != c && a != c) mesh.triangles.emplace_back(a, b, c);
  }
  return mesh;
}

MeshSolid ReadAscii(const std::string& data, const std::string& name) {
  MeshSolid mesh;
  mesh.source = name;
  Welder w{{}, &mesh};
  std::istringstream in(data);
  std::string line;
  int line_no = 0;
  std::vector<int> facet;
  bool saw_solid = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    const std::string where = Str(name, ":", line_no);
    if (word == "solid") {
      saw_solid = true;
    } else if (word == "vertex") {
      double x, y, z;
      POVSCAN_THROW_UNLESS(
          static_cast<bool>(ls >> x >> y >> z), where, "expected 'vertex x y z', got '", line, "'");
      // STL stores floats: a coordinate beyond float's range is refused, not converted (UB).
      constexpr double kMax = std::numeric_limits<float>::max();
      for (double v : {x, y, z})
        POVSCAN_THROW_UNLESS(std::abs(v) <= kMax, where, "coordinate ", v, " does not fit a float");
      facet.push_back(w.Add(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)));
    } else if (word == "endfacet") {
      POVSCAN_THROW_UNLESS(
          facet.size() == 3, where, "facet has ", facet.size(), " vertices; expected 3");
      if (facet[0] != facet[1] && facet[1] != facet[2] && facet[0] != facet[2])
        mesh.triangles.emplace_back(facet[0], facet[1], facet[2]);
      facet.clear();
    } else if (word == "facet" || word == "outer" || word == "endloop" || word == "endsolid") {
    } else {
      throw Error(where, Str("unexpected token '", word, "' in ASCII STL"));
    }
  }
  POVSCAN_THROW_UNLESS(
      saw_solid, name, "not an STL file (no 'solid' header and wrong size for binary)");
  return mesh;
}

}  // namespace

MeshSolid ParseStl(const std::string& data, const std::string& name) {
  MeshSolid mesh = LooksBinary(data) ? ReadBinary(data, name) : ReadAscii(data, name);
  POVSCAN_THROW_UNLESS(!mesh.triangles.empty(), name, "STL has no triangles");
  return mesh;
}

MeshSolid ReadStl(const std::filesystem::path& file) {
  // Only a regular file: a device or a FIFO (/dev/zero, say) would be read for ever.
  std::error_code ec;
  POVSCAN_THROW_UNLESS(std::filesystem::is_regular_file(file, ec),
                       file.string(),
                       "no such STL file (or not a regular file)",
                       SystemReason(ec));
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot open STL file");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseStl(data, file.string());
}

void WriteBinaryStl(const MeshSolid& mesh, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write STL file");
  char header[80] = {};
  std::strncpy(header, "povscan binary STL", sizeof(header) - 1);
  out.write(header, 80);
  const uint32_t n = static_cast<uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    float v[12] = {float(nrm.x()),
                   float(nrm.y()),
                   float(nrm.z()),
                   float(a.x()),
                   float(a.y()),
                   float(a.z()),
                   float(b.x()),
                   float(b.y()),
                   float(b.z()),
                   float(c.x()),
                   float(c.y()),
                   float(c.z())};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
    const uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

}  // namespace povscan
