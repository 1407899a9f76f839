#pragma once
// Random 2.5D moulds for trying planners on parts nobody tuned them for (#18): a base plate and a
// handful of features on it, each drawn from ranges: bosses (rectangular or round, drafted, with
// a convex round at the top and a concave one at the foot), ribs, walls at any angle in plan,
// pockets walled by a mitred frame with drafted faces, and spherical domes. Everything is exact
// geometry (a box and closed meshes), so the truth of every point is known. The draws use
// mt19937_64's standard sequence only (not std::uniform_*_distribution, which differ between
// standard libraries), so a seed draws the same features everywhere; the vertices go through libm
// and may differ in their last bits between platforms.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/scene.h"
#include "core/yaml_reader.h"

namespace povscan::parts {

/// The kinds of feature a random mould may have.
enum class FeatureKind {
  kBoss,    ///< A rectangular or round block: draft, top round, foot round.
  kRib,     ///< A thin blade 2-5 mm wide, at any angle in plan.
  kWall,    ///< A long wall 6-12 mm thick, at any angle in plan, in the upper half of the heights.
  kPocket,  ///< A rectangular pocket walled by a mitred frame; inner and outer faces drafted.
  kDome,    ///< A spherical cap, faceted (freeform).
};
/// Names: boss, rib, wall, pocket, dome.
const EnumNames<FeatureKind>& FeatureKindNames();

/// The ranges parts are drawn from (`random_moulds:` in a parts file); [min, max] pairs.
struct RandomMouldParams {
  int count{20};                     ///< Parts to make.
  uint64_t seed{1};                  ///< Part k uses seed + k.
  Eigen::Vector2d size_mm{70, 130};  ///< Plate sides, x and y apart.
  double plate_mm{10};               ///< Plate thickness (floor top).
  Eigen::Vector2d features{3, 7};    ///< Features per part.
  Eigen::Vector2d height_mm{5, 25};  ///< Feature tops above the floor.
  Eigen::Vector2d draft_deg{0, 12};  ///< Side drafts.
  Eigen::Vector2d fillet_mm{0, 4};   ///< Top and foot round radii.
  double margin_mm{5};               ///< Scan region inside the plate.
  std::vector<FeatureKind> kinds{FeatureKind::kBoss,
                                 FeatureKind::kRib,
                                 FeatureKind::kWall,
                                 FeatureKind::kPocket,
                                 FeatureKind::kDome};  ///< Drawn from with equal odds.

  /// Throws Error at `source_of(key)` (the key's file:line) for an empty or inverted range or
  /// values outside what the generator can build (a plate under 50 mm, rounds over 5, features
  /// over 50, heights over 100).
  void Check(const std::function<std::string(const std::string& key)>& source_of) const;
};

/// Loads `random_moulds:` (unknown keys are errors) and checks it.
RandomMouldParams LoadRandomMouldParams(const YamlNode& node);

/// One generated part.
struct RandomMould {
  uint64_t seed{0};                        ///< The seed it was drawn with.
  BoxSolid plate;                          ///< The base plate, its top at z = plate_mm.
  std::vector<MeshSolid> meshes;           ///< Bosses, ribs, walls, pocket frames, domes.
  std::vector<std::string> features;       ///< One line per feature, for the part's README.
  Eigen::Vector2d region_min, region_max;  ///< The scan region: the plate less the margin.

  /// Plate and meshes as one workpiece (Lambertian, albedo 0.6).
  Workpiece ToWorkpiece() const;
};

/// The part of `seed` drawn from `params` (features placed wholly on the plate).
RandomMould MakeRandomMould(const RandomMouldParams& params, uint64_t seed);

}  // namespace povscan::parts
