#include "cloud/ply_io.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/system_reason.h"

namespace povscan::cloud {

static_assert(std::endian::native == std::endian::little,
              "PLY writer assumes a little-endian host");

namespace {

std::string Header(size_t vertices, bool rejected = false) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment povscan point cloud, mm, world frame\n"
    << "element vertex " << vertices << "\n"
    << "property float x\nproperty float y\nproperty float z\n"
    << "property int frame\nproperty uchar camera\nproperty int column\n"
    << "property float row\nproperty float intensity\n"
    << "property float nx\nproperty float ny\nproperty float nz\n";
  if (rejected) h << "property uchar reason\nproperty float error\n";
  h << "end_header\n";
  return h.str();
}

// The vertices' binary records, 41 bytes each.
std::vector<char> Body(const PointCloud& cloud) {
  std::vector<char> buf;
  buf.reserve(cloud.size() * 41);
  auto put = [&](const auto& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(v));
  };
  for (const CloudPoint& q : cloud) {
    POVSCAN_THROW_UNLESS(q.frame <= uint32_t{std::numeric_limits<int32_t>::max()},
                         "PLY",
                         "frame ",
                         q.frame,
                         " does not fit the cloud's int frame property");
    put(static_cast<float>(q.p_W.x()));
    put(static_cast<float>(q.p_W.y()));
    put(static_cast<float>(q.p_W.z()));
    put(static_cast<int32_t>(q.frame));  // int: Open3D's tensor reader drops uint and ushort
    put(q.camera);
    put(static_cast<int32_t>(q.column));
    put(q.row);
    put(q.intensity);
    put(q.view_W.x());
    put(q.view_W.y());
    put(q.view_W.z());
  }
  return buf;
}

void Put(std::FILE* f, const char* data, size_t n, const std::filesystem::path& file) {
  POVSCAN_THROW_UNLESS(std::fwrite(data, 1, n, f) == n,
                       file.string(),
                       "error while writing PLY file: ",
                       std::strerror(errno));
}

}  // namespace

void WritePly(const PointCloud& cloud, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write PLY file");
  out << Header(cloud.size());
  const std::vector<char> buf = Body(cloud);
  out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out.close();
  POVSCAN_THROW_UNLESS(!out.fail(), file.string(), "error while writing PLY file");
}

PlyWriter::PlyWriter(std::filesystem::path file, bool rejected)
    : file_(std::move(file)), body_(file_.string() + ".body.tmp"), rejected_(rejected) {
  out_ = std::fopen(body_.c_str(), "wb");
  POVSCAN_THROW_UNLESS(out_, body_.string(), "cannot write PLY file: ", std::strerror(errno));
}

PlyWriter::~PlyWriter() {
  if (out_) std::fclose(out_);
  std::error_code ec;
  std::filesystem::remove(body_, ec);
}

void PlyWriter::Append(const PointCloud& points) {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "PLY file already closed");
  POVSCAN_THROW_UNLESS(!rejected_, file_.string(), "a rejected-points PLY needs their reasons");
  const std::vector<char> buf = Body(points);
  Put(out_, buf.data(), buf.size(), body_);
  count_ += points.size();
}

void PlyWriter::AppendRejected(const PointCloud& points,
                               const std::vector<uint8_t>& reasons,
                               const std::vector<float>& errors) {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "PLY file already closed");
  POVSCAN_THROW_UNLESS(
      rejected_ && reasons.size() == points.size() && errors.size() == points.size(),
      file_.string(),
      "rejected points need one reason and one error each");
  const std::vector<char> records = Body(points);
  std::vector<char> buf;
  buf.reserve(points.size() * 46);
  for (size_t i = 0; i < points.size(); ++i) {
    buf.insert(buf.end(), records.begin() + 41 * i, records.begin() + 41 * (i + 1));
    buf.push_back(static_cast<char>(reasons[i]));
    const char* e = reinterpret_cast<const char*>(&errors[i]);
    buf.insert(buf.end(), e, e + sizeof(float));
  }
  Put(out_, buf.data(), buf.size(), body_);
  count_ += points.size();
}

void PlyWriter::Close() {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "PLY file already closed");
  POVSCAN_THROW_UNLESS(std::fclose(out_) == 0, body_.string(), "error while writing PLY file");
  out_ = nullptr;
  const std::filesystem::path tmp = file_.string() + ".tmp";
  std::FILE* out = std::fopen(tmp.c_str(), "wb");
  POVSCAN_THROW_UNLESS(out, tmp.string(), "cannot write PLY file: ", std::strerror(errno));
  std::FILE* in = std::fopen(body_.c_str(), "rb");
  try {
    POVSCAN_THROW_UNLESS(in, body_.string(), "cannot read PLY body: ", std::strerror(errno));
    const std::string header = Header(count_, rejected_);
    Put(out, header.data(), header.size(), tmp);
    std::vector<char> chunk(1 << 20);
    for (size_t n; (n = std::fread(chunk.data(), 1, chunk.size(), in)) > 0;)
      Put(out, chunk.data(), n, tmp);
    std::fclose(in);
    in = nullptr;
    POVSCAN_THROW_UNLESS(std::fclose(out) == 0, tmp.string(), "error while writing PLY file");
    out = nullptr;
  } catch (...) {
    if (in) std::fclose(in);
    if (out) std::fclose(out);
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::filesystem::rename(tmp, file_);
  std::filesystem::remove(body_);
}

namespace {

// A vertex property: its name, its PLY type and the type's other name, its size in a binary body.
struct Property {
  const char* name;
  const char* type;
  const char* alias;
  size_t bytes;
};
// The layout WritePly writes (types every PLY reader keeps: Open3D's tensor reader drops uint,
// ushort, short and char), and the one povscan wrote before (uint frame, ushort column, no view
// direction), still read so that older scan folders open.
constexpr Property kCurrent[] = {{"x", "float", "float32", 4},
                                 {"y", "float", "float32", 4},
                                 {"z", "float", "float32", 4},
                                 {"frame", "int", "int32", 4},
                                 {"camera", "uchar", "uint8", 1},
                                 {"column", "int", "int32", 4},
                                 {"row", "float", "float32", 4},
                                 {"intensity", "float", "float32", 4},
                                 {"nx", "float", "float32", 4},
                                 {"ny", "float", "float32", 4},
                                 {"nz", "float", "float32", 4}};
constexpr Property kLegacy[] = {{"x", "float", "float32", 4},
                                {"y", "float", "float32", 4},
                                {"z", "float", "float32", 4},
                                {"frame", "uint", "uint32", 4},
                                {"camera", "uchar", "uint8", 1},
                                {"column", "ushort", "uint16", 2},
                                {"row", "float", "float32", 4},
                                {"intensity", "float", "float32", 4}};

// One of the two layouts.
struct Layout {
  const Property* properties;
  size_t count;
  size_t bytes;  // a binary vertex
};
constexpr Layout kLayouts[] = {{kCurrent, std::size(kCurrent), 41},
                               {kLegacy, std::size(kLegacy), 27}};

struct PlyHeader {
  bool binary{false};
  size_t vertices{0};
  size_t body{0};                 // offset of the first vertex
  const Layout* layout{nullptr};  // which properties
  size_t Bytes() const { return layout->bytes; }
};

// The layout whose properties are `props` (type, name), or null.
const Layout* MatchLayout(const std::vector<std::pair<std::string, std::string>>& props) {
  for (const Layout& l : kLayouts) {
    bool same = props.size() == l.count;
    for (size_t i = 0; same && i < l.count; ++i)
      same = props[i].second == l.properties[i].name &&
             (props[i].first == l.properties[i].type || props[i].first == l.properties[i].alias);
    if (same) return &l;
  }
  return nullptr;
}

// Reads the header: "ply", one format, one `vertex` element with the properties of a Layout.
PlyHeader ParseHeader(const std::string& data, const std::string& name) {
  PlyHeader h;
  size_t pos = 0, line_no = 0;
  bool format = false, element = false;
  std::vector<std::pair<std::string, std::string>> props;
  std::string where_props;
  for (;;) {
    const size_t end = data.find('\n', pos);
    POVSCAN_THROW_UNLESS(end != std::string::npos, name, "PLY header has no end_header");
    const std::string line = data.substr(pos, end - pos);
    pos = end + 1;
    const std::string where = Str(name, ":", ++line_no);
    if (line_no == 1) {
      POVSCAN_THROW_UNLESS(line == "ply", name, "not a PLY file");
      continue;
    }
    if (line == "end_header") break;
    std::istringstream ls(line);
    std::string w, a, b, extra;
    ls >> w;
    if (w == "comment" || w == "obj_info") continue;
    ls >> a >> b;
    POVSCAN_THROW_UNLESS(!(ls >> extra), where, "unexpected PLY header line '", line, "'");
    if (w == "format") {
      POVSCAN_THROW_UNLESS(!format && (a == "binary_little_endian" || a == "ascii") && b == "1.0",
                           where,
                           "unsupported PLY format '",
                           line,
                           "'; expected ascii or binary_little_endian 1.0");
      format = true;
      h.binary = a == "binary_little_endian";
    } else if (w == "element") {
      POVSCAN_THROW_UNLESS(!element && a == "vertex",
                           where,
                           "unexpected PLY element '",
                           line,
                           "'; a povscan cloud has one element, vertex");
      element = true;
      const auto r = std::from_chars(b.data(), b.data() + b.size(), h.vertices);
      POVSCAN_THROW_UNLESS(r.ec == std::errc() && r.ptr == b.data() + b.size(),
                           where,
                           "vertex count '",
                           b,
                           "' is not a whole number");
    } else if (w == "property") {
      POVSCAN_THROW_UNLESS(element && props.size() < std::size(kCurrent),
                           where,
                           "unexpected PLY vertex property '",
                           line,
                           "'");
      props.emplace_back(a, b);
      if (where_props.empty()) where_props = where;
    } else {
      throw Error(where, Str("unexpected PLY header line '", line, "'"));
    }
  }
  POVSCAN_THROW_UNLESS(format && element, name, "PLY header has no format or no vertex element");
  h.layout = MatchLayout(props);
  POVSCAN_THROW_UNLESS(
      h.layout,
      where_props.empty() ? name : where_props,
      "unexpected PLY vertex property list; expected float x, y, z, int frame, uchar "
      "camera, int column, float row, intensity, nx, ny, nz");
  h.body = pos;
  return h;
}

bool Finite(const CloudPoint& q) {
  return q.p_W.allFinite() && std::isfinite(q.row) && std::isfinite(q.intensity) &&
         q.view_W.allFinite();
}

// Frame and column as stored (int in the current layout) within CloudPoint's types.
bool InRange(double frame, double camera, double column) {
  return frame >= 0 && frame <= std::numeric_limits<uint32_t>::max() && camera >= 0 &&
         camera <= 255 && column >= 0 && column <= 65535;
}

template <typename T>
T Get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Vertex i of a binary body at p (h.Bytes()).
CloudPoint DecodeBinary(const char* p, size_t i, const PlyHeader& h, const std::string& name) {
  CloudPoint q;
  const bool current = h.layout == &kLayouts[0];
  q.p_W = Eigen::Vector3d(Get<float>(p), Get<float>(p + 4), Get<float>(p + 8));
  const double frame = current ? Get<int32_t>(p + 12) : Get<uint32_t>(p + 12);
  const double column = current ? Get<int32_t>(p + 17) : Get<uint16_t>(p + 17);
  const size_t rest = current ? 21 : 19;
  POVSCAN_THROW_UNLESS(InRange(frame, 0, column),
                       name,
                       "PLY vertex ",
                       i,
                       " has a value out of its property's range");
  q.frame = static_cast<uint32_t>(frame);
  q.camera = Get<uint8_t>(p + 16);
  q.column = static_cast<uint16_t>(column);
  q.row = Get<float>(p + rest);
  q.intensity = Get<float>(p + rest + 4);
  if (current)
    q.view_W = Eigen::Vector3f(
        Get<float>(p + rest + 8), Get<float>(p + rest + 12), Get<float>(p + rest + 16));
  POVSCAN_THROW_UNLESS(Finite(q), name, "PLY vertex ", i, " is not finite");
  return q;
}

// A binary body must hold exactly the header's vertices.
void CheckBinarySize(size_t bytes, const PlyHeader& h, const std::string& name) {
  POVSCAN_THROW_UNLESS(bytes / h.Bytes() >= h.vertices,
                       name,
                       "PLY file ends after ",
                       bytes / h.Bytes(),
                       " of ",
                       h.vertices,
                       " vertices");
  POVSCAN_THROW_UNLESS(bytes == h.vertices * h.Bytes(),
                       name,
                       "PLY file has ",
                       bytes - h.vertices * h.Bytes(),
                       " bytes after its ",
                       h.vertices,
                       " vertices");
}

PointCloud ParseBinary(const std::string& data, const PlyHeader& h, const std::string& name) {
  CheckBinarySize(data.size() - h.body, h, name);
  PointCloud cloud(h.vertices);
  const char* p = data.data() + h.body;
  for (size_t i = 0; i < h.vertices; ++i, p += h.Bytes()) cloud[i] = DecodeBinary(p, i, h, name);
  return cloud;
}

// Vertex i of an ASCII body from `in`.
CloudPoint ReadAscii(std::istream& in, size_t i, const PlyHeader& h, const std::string& name) {
  double x, y, z, frame, cam, column, row, intensity, nx = 0, ny = 0, nz = 0;
  in >> x >> y >> z >> frame >> cam >> column >> row >> intensity;
  if (h.layout == &kLayouts[0]) in >> nx >> ny >> nz;
  POVSCAN_THROW_UNLESS(!in.fail(),
                       name,
                       "PLY file ends after ",
                       i,
                       " of ",
                       h.vertices,
                       " vertices (or a value is not a number)");
  constexpr double kFloat = std::numeric_limits<float>::max();
  const bool whole =
      frame == std::floor(frame) && cam == std::floor(cam) && column == std::floor(column);
  POVSCAN_THROW_UNLESS(whole && InRange(frame, cam, column) && std::abs(row) <= kFloat &&
                           std::abs(intensity) <= kFloat && std::abs(nx) <= kFloat &&
                           std::abs(ny) <= kFloat && std::abs(nz) <= kFloat,
                       name,
                       "PLY vertex ",
                       i,
                       " has a value out of its property's range");
  CloudPoint q;
  q.p_W = Eigen::Vector3d(x, y, z);
  q.frame = static_cast<uint32_t>(frame);
  q.camera = static_cast<uint8_t>(cam);
  q.column = static_cast<uint16_t>(column);
  q.row = static_cast<float>(row);
  q.intensity = static_cast<float>(intensity);
  q.view_W = Eigen::Vector3f(nx, ny, nz);
  POVSCAN_THROW_UNLESS(Finite(q), name, "PLY vertex ", i, " is not finite");
  return q;
}

PointCloud ParseAscii(const std::string& data, const PlyHeader& h, const std::string& name) {
  // Eight (or eleven) numbers and their separators: at least 16 bytes a vertex (this bounds the
  // allocation).
  POVSCAN_THROW_UNLESS(h.vertices <= (data.size() - h.body) / 16,
                       name,
                       "PLY file is too short for ",
                       h.vertices,
                       " vertices");
  std::istringstream in(data.substr(h.body));
  PointCloud cloud(h.vertices);
  for (size_t i = 0; i < h.vertices; ++i) cloud[i] = ReadAscii(in, i, h, name);
  return cloud;
}

// The header of `file` (read up to its end_header line, at most 64 KiB), with `in` left at the
// first vertex.
PlyHeader ReadHeader(std::ifstream& in, const std::string& name) {
  std::string head, line;
  while (head.size() < (64 << 10) && std::getline(in, line)) {
    head += line + "\n";
    if (line == "end_header") return ParseHeader(head, name);
  }
  throw Error(name, "PLY header has no end_header");
}

}  // namespace

PointCloud ParsePly(const std::string& data, const std::string& name) {
  const PlyHeader h = ParseHeader(data, name);
  return h.binary ? ParseBinary(data, h, name) : ParseAscii(data, h, name);
}

PointCloud ReadPly(const std::filesystem::path& file) {
  std::error_code ec;
  POVSCAN_THROW_UNLESS(std::filesystem::is_regular_file(file, ec),
                       file.string(),
                       "no such PLY file (or not a regular file)",
                       SystemReason(ec));
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot open PLY file");
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParsePly(data, file.string());
}

PointCloud ReadPlyEvery(const std::filesystem::path& file,
                        size_t max_points,
                        size_t* total,
                        size_t* stride) {
  const std::string name = file.string();
  std::error_code ec;
  POVSCAN_THROW_UNLESS(std::filesystem::is_regular_file(file, ec),
                       name,
                       "no such PLY file (or not a regular file)",
                       SystemReason(ec));
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), name, "cannot open PLY file");
  const PlyHeader h = ReadHeader(in, name);
  const size_t k =
      std::max<size_t>(1, (h.vertices + max_points - 1) / std::max<size_t>(1, max_points));
  if (total) *total = h.vertices;
  if (stride) *stride = k;
  PointCloud out;
  if (!h.binary) {
    for (size_t i = 0; i < h.vertices; ++i) {
      const CloudPoint q = ReadAscii(in, i, h, name);
      if (i % k == 0) out.push_back(q);
    }
    return out;
  }
  const auto body = std::filesystem::file_size(file, ec) - static_cast<uint64_t>(in.tellg());
  CheckBinarySize(ec ? 0 : body, h, name);
  out.reserve(h.vertices / k + 1);
  std::vector<char> chunk(h.Bytes() * 65536);
  for (size_t i = 0; i < h.vertices;) {
    const size_t n = std::min<size_t>(65536, h.vertices - i);
    in.read(chunk.data(), static_cast<std::streamsize>(n * h.Bytes()));
    POVSCAN_THROW_UNLESS(in.good(), name, "cannot read PLY vertices ", i, "..", i + n);
    for (size_t m = 0; m < n; ++m, ++i)
      if (i % k == 0) out.push_back(DecodeBinary(chunk.data() + m * h.Bytes(), i, h, name));
  }
  return out;
}

}  // namespace povscan::cloud
