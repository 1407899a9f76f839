#include "cloud/ply_io.h"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace povscan::cloud {

static_assert(std::endian::native == std::endian::little,
              "PLY writer assumes a little-endian host");

namespace {

std::string Header(size_t vertices) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\ncomment povscan point cloud, mm, world frame\n"
    << "element vertex " << vertices << "\n"
    << "property float x\nproperty float y\nproperty float z\n"
    << "property uint frame\nproperty uchar camera\nproperty ushort column\n"
    << "property float row\nproperty float intensity\nend_header\n";
  return h.str();
}

// The vertices' binary records, 23 bytes each.
std::vector<char> Body(const PointCloud& cloud) {
  std::vector<char> buf;
  buf.reserve(cloud.size() * 23);
  auto put = [&](const auto& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    buf.insert(buf.end(), p, p + sizeof(v));
  };
  for (const CloudPoint& q : cloud) {
    put(static_cast<float>(q.p_W.x()));
    put(static_cast<float>(q.p_W.y()));
    put(static_cast<float>(q.p_W.z()));
    put(q.frame);
    put(q.camera);
    put(q.column);
    put(q.row);
    put(q.intensity);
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

PlyWriter::PlyWriter(std::filesystem::path file)
    : file_(std::move(file)), body_(file_.string() + ".body.tmp") {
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
  const std::vector<char> buf = Body(points);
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
    const std::string header = Header(count_);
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

PointCloud ReadPly(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot open PLY file");
  std::string line;
  std::getline(in, line);
  POVSCAN_THROW_UNLESS(line == "ply", file.string(), "not a PLY file");
  size_t n = 0;
  bool binary = false;
  std::vector<std::string> props;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") {
      std::string f;
      ls >> f;
      binary = f == "binary_little_endian";
      POVSCAN_THROW_UNLESS(binary || f == "ascii", file.string(), "unsupported PLY format ", f);
    } else if (w == "element") {
      std::string name;
      ls >> name >> n;
    } else if (w == "property") {
      std::string type, name;
      ls >> type >> name;
      props.push_back(name);
    }
  }
  const std::vector<std::string> expected = {
      "x", "y", "z", "frame", "camera", "column", "row", "intensity"};
  POVSCAN_THROW_UNLESS(props == expected, file.string(), "unexpected PLY vertex properties");
  PointCloud cloud(n);
  for (size_t i = 0; i < n; ++i) {
    CloudPoint& q = cloud[i];
    if (binary) {
      float xyz[3];
      in.read(reinterpret_cast<char*>(xyz), sizeof(xyz));
      in.read(reinterpret_cast<char*>(&q.frame), 4);
      in.read(reinterpret_cast<char*>(&q.camera), 1);
      in.read(reinterpret_cast<char*>(&q.column), 2);
      in.read(reinterpret_cast<char*>(&q.row), 4);
      in.read(reinterpret_cast<char*>(&q.intensity), 4);
      q.p_W = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
    } else {
      unsigned cam = 0;
      in >> q.p_W.x() >> q.p_W.y() >> q.p_W.z() >> q.frame >> cam >> q.column >> q.row >>
          q.intensity;
      q.camera = static_cast<uint8_t>(cam);
    }
    POVSCAN_THROW_UNLESS(
        in.good(), file.string(), "PLY file ends after ", i, " of ", n, " vertices");
  }
  return cloud;
}

}  // namespace povscan::cloud
