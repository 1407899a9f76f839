// ReadPlyPoints and ParsePlyPoints (cloud/ply_points.h): a reader of any PLY's vertex positions,
// after the format's description by Turk (1994), "The PLY Polygon File Format".

#include "cloud/ply_points.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "core/error.h"
#include "core/system_reason.h"

namespace povscan::cloud {
namespace fs = std::filesystem;
using Eigen::Vector3d;

namespace {

enum class PlyFormat { kAscii, kLittle, kBig };

struct PlyProperty {
  std::string name;
  int size{0};        // bytes of the value (of the list's items for a list)
  char kind{'f'};     // 'i' signed, 'u' unsigned, 'f' float
  int count_size{0};  // a list: bytes of its count; 0: a scalar
  char count_kind{'u'};
};

struct PlyElement {
  std::string name;
  size_t count{0};
  std::vector<PlyProperty> properties;
};

bool TypeOf(const std::string& t, int* size, char* kind) {
  static const std::map<std::string, std::pair<int, char>> types{{"char", {1, 'i'}},
                                                                 {"int8", {1, 'i'}},
                                                                 {"uchar", {1, 'u'}},
                                                                 {"uint8", {1, 'u'}},
                                                                 {"short", {2, 'i'}},
                                                                 {"int16", {2, 'i'}},
                                                                 {"ushort", {2, 'u'}},
                                                                 {"uint16", {2, 'u'}},
                                                                 {"int", {4, 'i'}},
                                                                 {"int32", {4, 'i'}},
                                                                 {"uint", {4, 'u'}},
                                                                 {"uint32", {4, 'u'}},
                                                                 {"float", {4, 'f'}},
                                                                 {"float32", {4, 'f'}},
                                                                 {"double", {8, 'f'}},
                                                                 {"float64", {8, 'f'}}};
  const auto it = types.find(t);
  if (it == types.end()) return false;
  *size = it->second.first;
  *kind = it->second.second;
  return true;
}

// One binary value of `size` bytes and `kind` at data[*pos], advancing *pos.
double BinaryValue(const std::string& data, size_t* pos, int size, char kind, bool big) {
  unsigned char b[8];
  std::memcpy(b, data.data() + *pos, size);
  *pos += size;
  if (big) std::reverse(b, b + size);
  switch (size * 4 + (kind == 'f' ? 2 : kind == 'i' ? 1 : 0)) {
    case 4:
      return static_cast<double>(b[0]);
    case 5:
      return static_cast<double>(static_cast<int8_t>(b[0]));
#define POVSCAN_PLY_CASE(S, K, T)  \
  case S * 4 + K: {                \
    T v;                           \
    std::memcpy(&v, b, S);         \
    return static_cast<double>(v); \
  }
      POVSCAN_PLY_CASE(2, 0, uint16_t)
      POVSCAN_PLY_CASE(2, 1, int16_t)
      POVSCAN_PLY_CASE(4, 0, uint32_t)
      POVSCAN_PLY_CASE(4, 1, int32_t)
      POVSCAN_PLY_CASE(4, 2, float)
      POVSCAN_PLY_CASE(8, 2, double)
#undef POVSCAN_PLY_CASE
  }
  return std::numeric_limits<double>::quiet_NaN();
}

struct PlyHeader {
  PlyFormat format{PlyFormat::kAscii};
  std::vector<PlyElement> elements;
  size_t body{0};  // offset of the first byte after end_header's line
};

PlyHeader ParsePlyHeader(const std::string& data, const std::string& f) {
  PlyHeader h;
  size_t pos = 0;
  // The next header line without its end of line; false at the end of the data, where no line
  // ends (a header line always ends in '\n', so the body starts after it).
  auto next_line = [&](std::string* line) {
    const size_t end = data.find('\n', pos);
    if (end == std::string::npos) return false;
    *line = data.substr(pos, end - pos);
    pos = end + 1;
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  };
  std::string line;
  POVSCAN_THROW_UNLESS(next_line(&line) && line == "ply", f + ":1", "not a PLY file");
  for (int n = 2;; ++n) {
    POVSCAN_THROW_UNLESS(next_line(&line), f, "the PLY header has no end_header");
    const std::string where = Str(f, ":", n);
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") {
      std::string extra;
      POVSCAN_THROW_UNLESS(!(ls >> extra), where, "unexpected PLY header line '", line, "'");
      break;
    }
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      if (fmt == "ascii")
        h.format = PlyFormat::kAscii;
      else if (fmt == "binary_little_endian")
        h.format = PlyFormat::kLittle;
      else if (fmt == "binary_big_endian")
        h.format = PlyFormat::kBig;
      else
        throw Error(where, Str("unknown PLY format '", fmt, "'"));
    } else if (word == "element") {
      PlyElement e;
      double count = -1;
      std::string c;
      ls >> e.name >> c;
      POVSCAN_THROW_UNLESS(ParseNumber(c, &count) && count >= 0 && count == std::floor(count) &&
                               count <= static_cast<double>(data.size()),
                           where,
                           "element '",
                           e.name,
                           "' has a count '",
                           c,
                           "' the file cannot hold");
      e.count = static_cast<size_t>(count);
      h.elements.push_back(e);
    } else if (word == "property") {
      POVSCAN_THROW_UNLESS(!h.elements.empty(), where, "a property before any element");
      PlyProperty p;
      std::string type;
      ls >> type;
      if (type == "list") {
        std::string ct, it;
        ls >> ct >> it;
        POVSCAN_THROW_UNLESS(TypeOf(ct, &p.count_size, &p.count_kind) && p.count_kind != 'f' &&
                                 TypeOf(it, &p.size, &p.kind),
                             where,
                             "bad list property types '",
                             ct,
                             " ",
                             it,
                             "'");
      } else {
        POVSCAN_THROW_UNLESS(TypeOf(type, &p.size, &p.kind), where, "unknown type '", type, "'");
      }
      ls >> p.name;
      h.elements.back().properties.push_back(p);
    } else {
      throw Error(where, Str("unexpected PLY header line '", line, "'"));
    }
  }
  h.body = pos;
  return h;
}

// Reads elements in order; the vertex element's x, y, z go to *points.
void ReadPlyBody(const std::string& data,
                 const PlyHeader& h,
                 const std::string& f,
                 std::vector<Vector3d>* points) {
  size_t pos = h.body;
  std::istringstream text(h.format == PlyFormat::kAscii ? data.substr(h.body) : std::string());
  const bool big = h.format == PlyFormat::kBig;
  auto value = [&](int size, char kind, const std::string& what) {
    if (h.format == PlyFormat::kAscii) {
      std::string word;
      double v = 0;
      POVSCAN_THROW_UNLESS(text >> word && ParseNumber(word, &v), f, "truncated or bad ", what);
      return v;
    }
    POVSCAN_THROW_UNLESS(pos <= data.size() && static_cast<size_t>(size) <= data.size() - pos,
                         f,
                         "truncated in ",
                         what);
    return BinaryValue(data, &pos, size, kind, big);
  };
  for (const PlyElement& e : h.elements) {
    const bool vertex = e.name == "vertex";
    int ix = -1, iy = -1, iz = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const auto& p = e.properties[k];
      if (!vertex || p.count_size) continue;
      if (p.name == "x") ix = static_cast<int>(k);
      if (p.name == "y") iy = static_cast<int>(k);
      if (p.name == "z") iz = static_cast<int>(k);
    }
    POVSCAN_THROW_UNLESS(
        !vertex || (ix >= 0 && iy >= 0 && iz >= 0), f, "the vertex element has no x, y and z");
    if (vertex) points->reserve(std::min(e.count, data.size() / 12));
    for (size_t n = 0; n < e.count; ++n) {
      Vector3d p;
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const auto& prop = e.properties[k];
        const std::string what = Str("element '", e.name, "' item ", n);
        if (prop.count_size) {
          const double items = value(prop.count_size, prop.count_kind, what);
          POVSCAN_THROW_UNLESS(items >= 0 && items <= data.size(), f, "bad list size in ", what);
          for (size_t i = 0; i < static_cast<size_t>(items); ++i) value(prop.size, prop.kind, what);
          continue;
        }
        const double v = value(prop.size, prop.kind, what);
        const int idx = static_cast<int>(k);
        if (idx == ix || idx == iy || idx == iz) {
          POVSCAN_THROW_UNLESS(std::isfinite(v), f, "vertex ", n, " has a non-finite coordinate");
          p[idx == ix ? 0 : idx == iy ? 1 : 2] = v;
        }
      }
      if (vertex) points->push_back(p);
    }
    if (vertex) return;
  }
  throw Error(f, "the PLY has no vertex element");
}

}  // namespace

std::vector<Vector3d> ParsePlyPoints(const std::string& data, const std::string& name) {
  const PlyHeader h = ParsePlyHeader(data, name);
  std::vector<Vector3d> points;
  ReadPlyBody(data, h, name, &points);
  POVSCAN_THROW_UNLESS(!points.empty(), name, "has no vertices");
  return points;
}

std::vector<Vector3d> ReadPlyPoints(const fs::path& file) {
  const std::string f = file.string();
  std::error_code ec;
  POVSCAN_THROW_UNLESS(fs::is_regular_file(file, ec),
                       f,
                       "no such PLY file (or not a regular file)",
                       SystemReason(ec));
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), f, "cannot read the cloud");
  std::ostringstream os;
  os << in.rdbuf();
  return ParsePlyPoints(os.str(), f);
}

}  // namespace povscan::cloud
