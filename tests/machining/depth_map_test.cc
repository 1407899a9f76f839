// The depth map: highest point per cell, the mask, the conservative surface (guard dilation and
// avoided holes), the images and their metadata, the comparison with the truth, and bad input.

#include "machining/depth_map.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "core/error.h"

namespace povscan::machining {
namespace {

namespace fs = std::filesystem;

cloud::CloudPoint Pt(double x, double y, double z) {
  cloud::CloudPoint p;
  p.p_W = {x, y, z};
  return p;
}

const Eigen::AlignedBox2d kRegion(Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 3));

TEST(DepthMapTest, KeepsTheHighestPointPerCellAndMarksEmptyCells) {
  const cloud::PointCloud c = {Pt(0.2, 0.2, 1), Pt(0.7, 0.4, 3), Pt(3.5, 2.5, 2), Pt(9, 9, 50)};
  const DepthMap m = BuildDepthMap(c, kRegion, 1.0, "test");
  ASSERT_EQ(m.height.nx, 4);
  ASSERT_EQ(m.height.ny, 3);
  EXPECT_FLOAT_EQ(m.height.At(0, 0), 3);
  EXPECT_EQ(m.count[m.height.Index(0, 0)], 2u);
  EXPECT_FLOAT_EQ(m.height.At(3, 2), 2);
  EXPECT_TRUE(std::isnan(m.height.At(1, 1)));
  EXPECT_DOUBLE_EQ(m.HoleArea(), 10.0);
}

TEST(DepthMapTest, ToolSurfaceGuardsEdgesAndAvoidsHoles) {
  // Points 0.5 mm apart fill a 7 x 7 map of 2 mm cells except a 3 x 3 cell gap; one high point.
  cloud::PointCloud c;
  const Eigen::AlignedBox2d region(Eigen::Vector2d(0, 0), Eigen::Vector2d(14, 14));
  for (int j = 0; j < 28; ++j)
    for (int i = 0; i < 28; ++i) {
      const double x = 0.25 + 0.5 * i, y = 0.25 + 0.5 * j;
      if (x > 4 && x < 10 && y > 4 && y < 10) continue;  // the gap: cells (2..4, 2..4)
      c.push_back(Pt(x, y, (i == 0 && j == 0) ? 7 : 1));
    }
  const DepthMap m = BuildDepthMap(c, region, 2.0, "test");
  // Guard 0: the gap stays a hole, filled to its border's highest height.
  const ToolSurface s0 = MakeToolSurface(m, 0, "test");
  EXPECT_EQ(s0.hole_components, 1);
  EXPECT_DOUBLE_EQ(s0.hole_area_mm2, 9 * 4.0);
  EXPECT_FLOAT_EQ(s0.z.At(3, 3), 1);
  EXPECT_FLOAT_EQ(s0.z.At(0, 0), 7);
  EXPECT_FLOAT_EQ(s0.z.At(1, 1), 1);
  // Guard 1: the high point spreads to its neighbours; the gap shrinks to its centre cell,
  // avoided at the height around it.
  const ToolSurface s1 = MakeToolSurface(m, 1, "test");
  EXPECT_FLOAT_EQ(s1.z.At(1, 1), 7);
  EXPECT_FLOAT_EQ(s1.z.At(2, 2), 1);
  EXPECT_DOUBLE_EQ(s1.hole_area_mm2, 4.0);
  EXPECT_EQ(s1.hole[s1.z.Index(3, 3)], 1);
  EXPECT_EQ(s1.hole[s1.z.Index(2, 2)], 0);
  for (float z : s1.z.z) EXPECT_TRUE(std::isfinite(z));
}

TEST(DepthMapTest, ImagesCarryScaleAndOrigin) {
  const fs::path dir =
      fs::temp_directory_path() / ("povscan_depth_test_" + std::to_string(getpid()));
  const cloud::PointCloud c = {Pt(0.2, 0.2, 1.25), Pt(3.5, 2.5, 2.5)};
  const Eigen::AlignedBox2d region(Eigen::Vector2d(-1.5, 0), Eigen::Vector2d(4, 3));
  const DepthMap m = BuildDepthMap(c, region, 0.5, "test");
  WriteDepthMap(m, dir);
  const HeightGrid back = ReadDepthTiff(dir / "depth.tif");
  EXPECT_EQ(back.nx, m.height.nx);
  EXPECT_EQ(back.ny, m.height.ny);
  EXPECT_DOUBLE_EQ(back.origin.x(), -1.5);
  EXPECT_DOUBLE_EQ(back.cell, 0.5);
  for (size_t k = 0; k < back.Size(); ++k) {
    if (m.Measured(k))
      EXPECT_FLOAT_EQ(back.z[k], m.height.z[k]);
    else
      EXPECT_TRUE(std::isnan(back.z[k]));
  }
  // The 16-bit grey-level image: 0 in holes, 1 at z_min, 65535 at z_max; row 0 is the top (high y).
  auto in = OIIO::ImageInput::open((dir / "depth.png").string());
  ASSERT_TRUE(in);
  EXPECT_NE(in->spec().get_string_attribute("ImageDescription").find("cell_mm=0.5"),
            std::string::npos);
  std::vector<uint16_t> grey(m.height.Size());
  ASSERT_TRUE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT16, grey.data()));
  const int nx = m.height.nx, ny = m.height.ny;
  EXPECT_EQ(grey[static_cast<size_t>(ny - 1) * nx + 3], 1);  // (0.2, 0.2): column 3, bottom row
  EXPECT_EQ(grey[0 * nx + 10], 65535);                       // (3.5, 2.5): column 10, top row
  EXPECT_EQ(grey[5], 0);
  std::ifstream yaml(dir / "depth.yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), {});
  EXPECT_NE(text.find("origin_x: -1.5"), std::string::npos);
  EXPECT_NE(text.find("z_max_mm: 2.5"), std::string::npos);
  fs::remove_all(dir);
}

TEST(DepthMapTest, ComparisonWithTheTruthSeparatesSteps) {
  // The part reaches past the region (a part's own edge is a step too).
  Workpiece w;
  w.parts.push_back(BoxSolid{{-1, -1, 0}, {2.2, 4, 5}});
  w.parts.push_back(BoxSolid{{2.2, -1, 0}, {5, 4, 1}});
  const RayCaster truth(w);
  cloud::PointCloud c;
  for (double x = 0.1; x < 4; x += 0.2)
    for (double y = 0.1; y < 3; y += 0.2) c.push_back(Pt(x, y, (x < 2.2 ? 5 : 1) + 0.01));
  const DepthMap m = BuildDepthMap(c, kRegion, 0.5, "test");
  const DepthComparison d = CompareDepth(m, truth, 0);
  EXPECT_EQ(d.cells_compared + d.step_cells, 48);
  EXPECT_EQ(d.step_cells, 6);  // the column of cells [2, 2.5] that holds the step
  EXPECT_NEAR(d.step_max_abs_mm, 0.01, 1e-5);
  // The true depth: the highest of the rays inside each cell, the lowest too.
  const TrueDepth t = CastTrueDepth(truth, m.height, 3, 0);
  EXPECT_FLOAT_EQ(t.max.At(4, 0), 5);
  EXPECT_FLOAT_EQ(t.min.At(4, 0), 1);
  EXPECT_FLOAT_EQ(t.max.At(3, 0), 5);
  EXPECT_FLOAT_EQ(t.min.At(3, 0), 5);
  // A step on a cell's edge (x = 2.5) counts for the cells on both sides.
  Workpiece edge;
  edge.parts.push_back(BoxSolid{{-1, -1, 0}, {2.5, 4, 5}});
  edge.parts.push_back(BoxSolid{{2.5, -1, 0}, {5, 4, 1}});
  EXPECT_EQ(CompareDepth(m, RayCaster(edge), 0).step_cells, 12);
  EXPECT_NEAR(d.rms_mm, 0.01, 1e-5);
  EXPECT_NEAR(d.max_abs_mm, 0.01, 1e-5);
  EXPECT_DOUBLE_EQ(d.hole_area_mm2, 0);
}

TEST(DepthMapTest, BadInputIsRefused) {
  try {
    BuildDepthMap({}, kRegion, 0.5, "scan/cloud.ply");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scan/cloud.ply: the scan has no points"),
              std::string::npos);
  }
  EXPECT_THROW(BuildDepthMap({Pt(20, 20, 1)}, kRegion, 0.5, "x"), Error);
  // 2 m x 2 m at 0.1 mm is 400 M cells: refused before anything is allocated.
  try {
    BuildDepthMap({Pt(1, 1, 1)}, {Eigen::Vector2d(0, 0), Eigen::Vector2d(2000, 2000)}, 0.1, "cell");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(BuildDepthMap({Pt(1, 1, 1)}, kRegion, -1, "cell"), Error);
}

}  // namespace
}  // namespace povscan::machining
