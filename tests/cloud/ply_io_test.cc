#include "cloud/ply_io.h"

#include <cstring>
#include <fstream>
#include <limits>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::cloud {
namespace {

TEST(PlyIoTest, BinaryRoundTrip) {
  PointCloud c;
  for (int i = 0; i < 100; ++i) {
    CloudPoint q;
    q.p_W = Eigen::Vector3d(i * 0.5, -i, 10 + 0.001 * i);
    q.frame = 1000 + i;
    q.camera = i % 2;
    q.column = 479 - i;
    q.row = 300.25f + i;
    q.intensity = 0.01f * i;
    q.view_W = Eigen::Vector3f(0.1f * (i % 3), -0.6f, 0.8f).normalized();
    c.push_back(q);
  }
  c[7].frame = 2147483647u;  // the largest frame an int property holds
  const auto dir = test::TempDir("ply");
  WritePly(c, dir / "c.ply");
  const PointCloud back = ReadPly(dir / "c.ply");
  ASSERT_EQ(back.size(), c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_TRUE(test::CompareMatrices(back[i].p_W, c[i].p_W, 1e-5));
    EXPECT_EQ(back[i].frame, c[i].frame);
    EXPECT_EQ(back[i].camera, c[i].camera);
    EXPECT_EQ(back[i].column, c[i].column);
    EXPECT_EQ(back[i].row, c[i].row);
    EXPECT_EQ(back[i].intensity, c[i].intensity);
    EXPECT_EQ(back[i].view_W, c[i].view_W);
  }
}

// Clouds written before the int / nx ny nz layout still read (a zero view direction).
TEST(PlyIoTest, ReadsTheLegacyLayout) {
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float "
      "y\nproperty float z\nproperty uint frame\nproperty uchar camera\nproperty ushort "
      "column\nproperty float row\nproperty float intensity\nend_header\n";
  const float xyz[3] = {1, 2, 3}, row_intensity[2] = {7.5f, 0.25f};
  const uint32_t frame = 4000000000u;
  const uint8_t camera = 1;
  const uint16_t column = 479;
  bytes.append(reinterpret_cast<const char*>(xyz), 12);
  bytes.append(reinterpret_cast<const char*>(&frame), 4);
  bytes.append(reinterpret_cast<const char*>(&camera), 1);
  bytes.append(reinterpret_cast<const char*>(&column), 2);
  bytes.append(reinterpret_cast<const char*>(row_intensity), 8);
  const PointCloud c = ParsePly(bytes, "old.ply");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].frame, frame);
  EXPECT_EQ(c[0].camera, 1);
  EXPECT_EQ(c[0].column, 479);
  EXPECT_EQ(c[0].row, 7.5f);
  EXPECT_EQ(c[0].intensity, 0.25f);
  EXPECT_EQ(c[0].view_W, Eigen::Vector3f::Zero());
}

TEST(PlyIoTest, ReadEveryKeepsEveryStrideThPointOfBothFormats) {
  PointCloud c;
  for (int i = 0; i < 200003; ++i) {  // more than one 65 536-vertex piece
    CloudPoint q;
    q.p_W = Eigen::Vector3d(i, -0.5 * i, 3);
    q.frame = i;
    c.push_back(q);
  }
  const auto dir = test::TempDir("ply_every");
  WritePly(c, dir / "c.ply");
  size_t total = 0, stride = 0;
  const PointCloud d = ReadPlyEvery(dir / "c.ply", 1000, &total, &stride);
  EXPECT_EQ(total, c.size());
  EXPECT_EQ(stride, 201u);  // the least stride that keeps at most 1000
  ASSERT_EQ(d.size(), (c.size() + stride - 1) / stride);
  for (size_t k = 0; k < d.size(); ++k) EXPECT_EQ(d[k].frame, c[k * stride].frame);
  EXPECT_EQ(ReadPlyEvery(dir / "c.ply", c.size(), &total, &stride).size(), c.size());
  EXPECT_EQ(stride, 1u);
  // ASCII, and a file cut short, as ReadPly refuses it.
  std::ofstream(dir / "a.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\nproperty uint frame\n"
                                  "property uchar camera\nproperty ushort column\nproperty float "
                                  "row\nproperty float intensity\nend_header\n"
                                  "1 2 3 7 0 5 1.5 0.5\n4 5 6 8 1 6 2.5 0.5\n7 8 9 9 0 7 3.5 0.5\n";
  const PointCloud a = ReadPlyEvery(dir / "a.ply", 2, &total, &stride);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[1].frame, 9u);
  std::filesystem::resize_file(dir / "c.ply", std::filesystem::file_size(dir / "c.ply") - 5);
  EXPECT_THROW(ReadPlyEvery(dir / "c.ply", 1000, nullptr, nullptr), Error);
}

TEST(PlyIoTest, HeaderIsStandardBinaryLittleEndian) {
  const auto dir = test::TempDir("ply");
  WritePly(PointCloud(3), dir / "c.ply");
  std::ifstream in(dir / "c.ply", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto end = all.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = all.substr(0, end);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(header.find("element vertex 3\n"), std::string::npos);
  // Only types Open3D's tensor reader keeps (no uint, ushort), and the view direction as normals.
  EXPECT_NE(header.find("property float x\nproperty float y\nproperty float z\nproperty int "
                        "frame\nproperty uchar camera\nproperty int column\nproperty float "
                        "row\nproperty float intensity\nproperty float nx\nproperty float "
                        "ny\nproperty float nz\n"),
            std::string::npos)
      << header;
  // 3 vertices of 4+4+4+4+1+4+4+4+4+4+4 = 41 bytes.
  EXPECT_EQ(all.size() - end - 11, 3u * 41u);
}

std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Streaming the points in pieces writes the same bytes as writing them at once, and nothing
// appears under the final name until Close().
TEST(PlyWriterTest, StreamedFileIsByteIdenticalToWritePly) {
  PointCloud c;
  for (int i = 0; i < 257; ++i) {
    CloudPoint q;
    q.p_W = Eigen::Vector3d(0.1 * i, 2.0 - i, 7.5);
    q.frame = i / 10;
    q.camera = i % 2;
    q.column = i;
    q.row = 0.5f * i;
    q.intensity = 0.001f * i;
    c.push_back(q);
  }
  const auto dir = test::TempDir("ply");
  WritePly(c, dir / "whole.ply");
  PlyWriter w(dir / "streamed.ply");
  for (size_t i = 0; i < c.size(); i += 50)
    w.Append(PointCloud(c.begin() + i, c.begin() + std::min(c.size(), i + 50)));
  w.Append({});
  EXPECT_EQ(w.size(), c.size());
  EXPECT_FALSE(std::filesystem::exists(dir / "streamed.ply"));
  w.Close();
  EXPECT_EQ(Slurp(dir / "streamed.ply"), Slurp(dir / "whole.ply"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 2);  // no temporaries
}

TEST(PlyWriterTest, AbandonedWriterLeavesNoFileAndKeepsTheOldOne) {
  const auto dir = test::TempDir("ply");
  WritePly(PointCloud(2), dir / "c.ply");
  const std::string before = Slurp(dir / "c.ply");
  {
    PlyWriter w(dir / "c.ply");
    w.Append(PointCloud(5));
  }  // an error stopped the scan before Close()
  EXPECT_EQ(Slurp(dir / "c.ply"), before);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1);
}

std::string Header(const std::string& format, const std::string& element = "element vertex 1") {
  return "ply\nformat " + format + " 1.0\n" + element +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty uint frame\n"
         "property uchar camera\nproperty ushort column\nproperty float row\n"
         "property float intensity\nend_header\n";
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ParsePly(bytes, "c.ply");
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for: " << bytes.substr(0, 200);
  return "";
}

TEST(PlyIoTest, ACountTheFileCannotHoldIsRefusedBeforeAnythingIsAllocated) {
  // 1e15 vertices would have been allocated (48 PB) before the first read.
  EXPECT_NE(ErrorOf(Header("binary_little_endian", "element vertex 1000000000000000"))
                .find("ends after 0 of 1000000000000000"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header("ascii", "element vertex 1000000000000000")).find("too short"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header("ascii", "element vertex -1")).find("not a whole number"),
            std::string::npos);
}

TEST(PlyIoTest, AnythingButWritePlysLayoutIsRefused) {
  const std::string v = std::string(27, '\0');  // one vertex of zeros
  // Another element (its count used to replace the vertex count), or a second vertex element.
  EXPECT_NE(ErrorOf(Header("binary_little_endian", "element face 0") + v).find("element"),
            std::string::npos);
  // A property of another type (a double read as a float).
  std::string h = Header("binary_little_endian");
  h.replace(h.find("float x"), 7, "double x");
  EXPECT_NE(ErrorOf(h + v).find("property"), std::string::npos);
  // Bytes after the vertices, a format other than 1.0, big-endian.
  EXPECT_NE(ErrorOf(Header("binary_little_endian") + v + "x").find("1 bytes after"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header("binary_big_endian") + v).find("unsupported"), std::string::npos);
  // Values out of their property's range, and non-finite ones.
  EXPECT_NE(ErrorOf(Header("ascii") + "1 2 3 4 300 5 6 7\n").find("out of its property"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header("ascii") + "1 2 3 4 1 70000 6 7\n").find("out of its property"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Header("ascii") + "1 nan 3 4 1 5 6 7\n").find("ends after 0"),
            std::string::npos);
  std::string nan_vertex = v;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_vertex.data() + 4, &nan, 4);
  EXPECT_NE(ErrorOf(Header("binary_little_endian") + nan_vertex).find("not finite"),
            std::string::npos);
  // A negative frame or column in the int layout is refused.
  const std::string current =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty "
      "float z\nproperty int frame\nproperty uchar camera\nproperty int column\nproperty float "
      "row\nproperty float intensity\nproperty float nx\nproperty float ny\nproperty float "
      "nz\nend_header\n";
  EXPECT_NE(ErrorOf(current + "1 2 3 -4 1 5 6 7 0 0 1\n").find("out of its property"),
            std::string::npos);
  EXPECT_NE(ErrorOf(current + "1 2 3 4 1 65536 6 7 0 0 1\n").find("out of its property"),
            std::string::npos);
  EXPECT_EQ(ParsePly(current + "1 2 3 4 1 5 6 7 0 0.6 0.8\n", "c.ply")[0].view_W.z(), 0.8f);
  // The ascii form WritePly's readers accept still reads.
  const PointCloud c = ParsePly(Header("ascii") + "1.5 2 3 4 1 5 6.25 0.5\n", "c.ply");
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].column, 5);
  EXPECT_EQ(c[0].row, 6.25f);
}

TEST(PlyWriterTest, UnwritableFolderNamesTheFile) {
  try {
    PlyWriter w("/nonexistent/dir/c.ply");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/c.ply"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace povscan::cloud
