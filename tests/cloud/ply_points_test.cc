#include "cloud/ply_points.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "cloud/ply_io.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/error_of.h"

namespace povscan::cloud {
namespace {

using test::ErrorOf;

// A header of `format` with `elements` (each "element ...\nproperty ...\n" text).
std::string Header(const std::string& format, const std::string& elements) {
  return "ply\nformat " + format + " 1.0\ncomment a user's cloud\n" + elements + "end_header\n";
}

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";

TEST(PlyPointsTest, TakesXYZByNameFromAnyAsciiLayout) {
  const auto p = ParsePlyPoints(
      Header("ascii",
             "element vertex 2\nproperty float z\nproperty double x\nproperty float y\n"
             "property uchar red\nproperty list uchar int idx\n"
             "element face 1\nproperty list uchar int vertex_indices\n") +
          "1 2 3 9 2 7 8\n4 5 6 9 0\n3 0 1 1\n",
      "a.ply");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], Eigen::Vector3d(2, 3, 1));  // by name, not by order
  EXPECT_EQ(p[1], Eigen::Vector3d(5, 6, 4));  // the list of 2 items before it was skipped
}

TEST(PlyPointsTest, ReadsBigEndianDoublesAfterAnElementWithLists) {
  std::string be = Header("binary_big_endian",
                          "element extra 1\nproperty list uchar short idx\nelement vertex 1\n"
                          "property double x\nproperty double y\nproperty double z\n");
  be += std::string("\x02\x00\x01\x00\x02", 5);
  for (double v : {1.5, -2.0, 7.25}) {
    unsigned char b[8];
    std::memcpy(b, &v, 8);
    std::reverse(b, b + 8);
    be.append(reinterpret_cast<char*>(b), 8);
  }
  const auto p = ParsePlyPoints(be, "b.ply");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0], Eigen::Vector3d(1.5, -2.0, 7.25));
}

TEST(PlyPointsTest, ReadsPovscansOwnCloud) {
  PointCloud pc(3);
  for (int i = 0; i < 3; ++i) pc[i].p_W = Eigen::Vector3d(i, 2 * i, 3 * i);
  const auto dir = test::TempDir("ply_points");
  WritePly(pc, dir / "c.ply");
  const auto p = ReadPlyPoints(dir / "c.ply");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[2], Eigen::Vector3d(2, 4, 6));
  EXPECT_NE(ErrorOf([&] { ReadPlyPoints(dir / "missing.ply"); }).find("missing.ply: no such"),
            std::string::npos);
}

TEST(PlyPointsTest, RefusesWhatItCannotReadNamingTheFile) {
  const std::string v1 = "element vertex 1\n" + kXyz;
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("ascii", v1) + "1 nan 3\n", "n.ply");
            }).find("n.ply: vertex 0 has a non-finite coordinate"),
            std::string::npos);
  // A count the bytes cannot hold is refused before anything is allocated.
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("binary_little_endian", "element vertex 1e15\n" + kXyz), "t");
            }).find("cannot hold"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("binary_little_endian", "element vertex 2\n" + kXyz) +
                                 std::string(12, '\0'),
                             "short.ply");
            }).find("truncated"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("ascii", "element vertex 1\nproperty float x\n") + "1\n", "z");
            }).find("no x, y and z"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("ascii", "element face 0\n"), "f.ply");
            }).find("no vertex element"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("ascii", "element vertex 0\n" + kXyz), "e");
            }).find("no vertices"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParsePlyPoints("solid stl\n", "s.stl"); }).find("s.stl:1: not a PLY"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(Header("ascii", "property float x\n"), "p");
            }).find("before any element"),
            std::string::npos);
  // Found by the ply fuzz target (corpus: end_header_without_end_of_line.ply): an end_header line
  // that ran into binary bytes and the end of the data set the body's offset past the data (UBSan:
  // pointer overflow). Bytes after end_header on its line, and a header line without its end of
  // line, are refused.
  const std::string v2 = "ply\nformat binary_big_endian 1.0\nelement vertex 1\n" + kXyz;
  EXPECT_NE(ErrorOf([&] {
              ParsePlyPoints(v2 + "end_header\t\xfc\x01\n", "eh.ply");
            }).find("eh.ply:7: unexpected PLY header line"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParsePlyPoints(v2 + "end_header", "eol.ply"); }).find("no end_header"),
            std::string::npos);
}

}  // namespace
}  // namespace povscan::cloud
