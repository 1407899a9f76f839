#include "cloud/ply_io.h"

#include <fstream>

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

}  // namespace
}  // namespace povscan::cloud
