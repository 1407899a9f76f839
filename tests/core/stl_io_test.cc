#include "core/stl_io.h"

#include <algorithm>
#include <fstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan {
namespace {

MeshSolid Tetrahedron() {
  MeshSolid m;
  m.vertices = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

TEST(StlIoTest, BinaryRoundTripWeldsVertices) {
  const auto dir = test::TempDir("stl");
  WriteBinaryStl(Tetrahedron(), dir / "t.stl");
  const MeshSolid m = ReadStl(dir / "t.stl");
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 4u);
}

TEST(StlIoTest, AsciiReadsTheSameMesh) {
  const auto dir = test::TempDir("stl");
  const MeshSolid t = Tetrahedron();
  {
    std::ofstream out(dir / "t.stl");
    out << "solid tet\n";
    for (const auto& tri : t.triangles) {
      out << " facet normal 0 0 0\n  outer loop\n";
      for (int k = 0; k < 3; ++k) {
        const auto& v = t.vertices[tri[k]];
        out << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
      }
      out << "  endloop\n endfacet\n";
    }
    out << "endsolid tet\n";
  }
  const MeshSolid m = ReadStl(dir / "t.stl");
  ASSERT_EQ(m.vertices.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 4u);
  for (const auto& v : t.vertices)
    EXPECT_EQ(std::count(m.vertices.begin(), m.vertices.end(), v), 1) << v.transpose();
}

TEST(StlIoTest, MalformedAsciiNamesTheLine) {
  const auto dir = test::TempDir("stl");
  {
    std::ofstream out(dir / "bad.stl");
    out << "solid x\n facet normal 0 0 1\n  outer loop\n   vertex 1 2\n";
  }
  try {
    ReadStl(dir / "bad.stl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.stl:4"), std::string::npos) << e.what();
  }
}

TEST(StlIoTest, OnlyARegularFileIsRead) {
  // /dev/zero would be read for ever; a folder is no STL either.
  for (const char* path : {"/dev/zero", "/tmp", "/nonexistent.stl"}) {
    try {
      ReadStl(path);
      FAIL() << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
}

TEST(StlIoTest, AsciiCoordinatesBeyondAFloatAreRefused) {
  // STL stores floats: 1e39 would have been converted to one (undefined behaviour).
  const std::string text =
      "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nendsolid\n";
  try {
    ParseStl(text, "big.stl");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("big.stl:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not fit a float"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace povscan
