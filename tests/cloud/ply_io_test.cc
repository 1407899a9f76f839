#include "cloud/ply_io.h"

#include <fstream>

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
    c.push_back(q);
  }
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
  }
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
  EXPECT_NE(header.find("property float x\nproperty float y\nproperty float z\n"),
            std::string::npos);
  // 3 vertices of 4+4+4+4+1+2+4+4 = 27 bytes.
  EXPECT_EQ(all.size() - end - 11, 3u * 27u);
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
