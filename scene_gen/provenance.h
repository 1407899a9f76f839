#pragma once
// An image's provenance, as RenderAll writes it beside the image (`image.png.key`, see
// scene_gen/povray_runner.h Provenance): the cache key, the POV-Ray version, the templates' hash
// and povray's render options. Images rendered on different machines (shards) are mixed only when
// they agree; this file parses the record and says where two differ. Pure logic.

#include <optional>
#include <string>

namespace povscan::scene_gen {

/// What one image was rendered by.
struct ImageProvenance {
  std::string key;        ///< The cache key (scene text, includes, everything below).
  std::string povray;     ///< povray's version line, e.g. "POV-Ray 3.7.0.10.unofficial".
  std::string templates;  ///< Hash of the POV-Ray templates (TemplatesKey).
  /// povray's render options without the rows (+SR/+ER), which each image has its own of.
  std::string settings;
  std::string rows;  ///< The rows rendered (+SR.. +ER..), empty for a full picture.
};

/// Parses the text of an `image.png.key` file. Throws Error naming `file` if a line is missing.
ImageProvenance ParseProvenance(const std::string& text, const std::string& file);

/// Where `a` and `b` differ in what makes images comparable (POV-Ray version, templates, render
/// settings), as "POV-Ray 'X' against 'Y'"; nullopt when images made by both can be mixed.
std::optional<std::string> ProvenanceDifference(const ImageProvenance& a, const ImageProvenance& b);

}  // namespace povscan::scene_gen
