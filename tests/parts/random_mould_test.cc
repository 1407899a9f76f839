#include "parts/random_mould.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"
#include "core/ray_caster.h"
#include "parts/prism.h"

namespace povscan::parts {
namespace {

TEST(RandomMouldTest, OneSeedOnePart) {
  RandomMouldParams p;
  const RandomMould a = MakeRandomMould(p, 7), b = MakeRandomMould(p, 7), c = MakeRandomMould(p, 8);
  EXPECT_EQ(a.features, b.features);
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i)
    EXPECT_EQ(a.meshes[i].vertices, b.meshes[i].vertices);
  EXPECT_NE(a.features, c.features);
}

TEST(RandomMouldTest, PartsAreClosedOnThePlateAndWithinTheRanges) {
  RandomMouldParams p;
  std::set<std::string> kinds_seen;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const RandomMould m = MakeRandomMould(p, seed);
    const Eigen::Vector3d size = m.plate.max - m.plate.min;
    EXPECT_GE(size.minCoeff(), std::min(70.0, p.plate_mm));  // the plate's z size is plate_mm
    EXPECT_GE(std::min(size.x(), size.y()), 70);
    EXPECT_LE(std::max(size.x(), size.y()), 130);
    EXPECT_EQ(m.plate.max.z(), p.plate_mm);
    EXPECT_GE(m.features.size(), 3u);
    EXPECT_LE(m.features.size(), 7u);
    for (const auto& f : m.features) kinds_seen.insert(f.substr(0, f.find(',')));
    for (const MeshSolid& mesh : m.meshes) {
      EXPECT_TRUE(IsClosedManifold(mesh)) << "seed " << seed;
      EXPECT_GT(SignedVolume(mesh), 0) << "seed " << seed;
      for (const auto& v : mesh.vertices) {
        EXPECT_GE(v.z(), p.plate_mm - 1 - 1e-9);
        EXPECT_LE(v.z(), p.plate_mm + p.height_mm[1] + 1e-9);
        EXPECT_LE(std::abs(v.x()), size.x() / 2) << "seed " << seed << " " << mesh.source;
        EXPECT_LE(std::abs(v.y()), size.y() / 2) << "seed " << seed << " " << mesh.source;
      }
    }
    // Seen from above, every point of the region is on the part, no higher than the tallest
    // feature and no lower than the floor.
    const RayCaster rc(m.ToWorkpiece());
    for (double x = m.region_min.x(); x <= m.region_max.x(); x += 7.3)
      for (double y = m.region_min.y(); y <= m.region_max.y(); y += 7.3) {
        const auto hit = rc.Cast({x, y, 500}, {0, 0, -1});
        ASSERT_TRUE(hit);
        EXPECT_GE(hit->p_W.z(), p.plate_mm - 1e-6);
        EXPECT_LE(hit->p_W.z(), p.plate_mm + p.height_mm[1] + 1e-6);
      }
  }
  EXPECT_EQ(kinds_seen, (std::set<std::string>{"boss", "rib", "wall", "pocket", "dome"}));
}

TEST(RandomMouldTest, TheMostExtremeRangesStillFitThePlate) {
  RandomMouldParams p;
  p.size_mm = {50, 50};
  p.fillet_mm = {5, 5};
  p.draft_deg = {30, 30};
  p.height_mm = {100, 100};
  p.features = {50, 50};
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    const RandomMould m = MakeRandomMould(p, seed);
    for (const MeshSolid& mesh : m.meshes) {
      EXPECT_TRUE(IsClosedManifold(mesh)) << "seed " << seed << " " << mesh.source;
      for (const auto& v : mesh.vertices) {
        EXPECT_LT(std::abs(v.x()), 25) << "seed " << seed << " " << mesh.source;
        EXPECT_LT(std::abs(v.y()), 25) << "seed " << seed << " " << mesh.source;
        EXPECT_GE(v.z(), p.plate_mm - 1 - 1e-9);
      }
    }
  }
}

TEST(RandomMouldTest, KindsAndCountsFollowTheParams) {
  RandomMouldParams p;
  p.kinds = {FeatureKind::kPocket};
  p.features = {2, 2};
  const RandomMould m = MakeRandomMould(p, 3);
  ASSERT_EQ(m.features.size(), 2u);
  EXPECT_EQ(m.meshes.size(), 8u);  // four mitred sides each
  for (const auto& side : m.meshes) EXPECT_EQ(side.triangles.size(), 12u);  // a hexahedron
  p.kinds = {FeatureKind::kDome};
  const RandomMould d = MakeRandomMould(p, 4);
  ASSERT_EQ(d.meshes.size(), 2u);
  for (const auto& dome : d.meshes) {
    EXPECT_EQ(dome.source, "dome");
    EXPECT_TRUE(IsClosedManifold(dome));
  }
}

TEST(RandomMouldTest, LoadRefusesBadRanges) {
  auto load = [](const std::string& text) {
    return LoadRandomMouldParams(LoadYamlString(text, "parts.yaml"));
  };
  EXPECT_EQ(load("{count: 3, seed: 9, kinds: [rib, dome]}").kinds.size(), 2u);
  EXPECT_THROW(load("{height_mm: [20, 5]}"), Error);
  EXPECT_THROW(load("{size_mm: [10, 20]}"), Error);
  EXPECT_THROW(load("{size_mm: [49, 60]}"), Error);
  EXPECT_THROW(load("{features: [1.5, 3]}"), Error);
  EXPECT_THROW(load("{kinds: [boss, hole]}"), Error);
  EXPECT_THROW(load("{kinds: []}"), Error);
  EXPECT_THROW(load("{count: 0}"), Error);
  EXPECT_THROW(load("{draft_deg: [0, .nan]}"), Error);
  EXPECT_THROW(load("{colour: red}"), Error);
  try {
    load("{fillet_mm: [0, 5.5]}");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fillet_mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace povscan::parts
