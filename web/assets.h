#pragma once
// The page's files, embedded in the binary at build time (web/embed.cmake): the viewer's HTML,
// CSS and JavaScript (web/page/) and three.js r111 with its OrbitControls from Debian's
// libjs-three. The live server serves them; the HTML report inlines them.

#include <string>
#include <string_view>
#include <vector>

namespace povscan::web {

/// One embedded file.
struct Asset {
  std::string_view name;  ///< "viewer.js", "three.min.js", ...
  std::string_view data;  ///< Its bytes.
};

/// Every embedded file.
const std::vector<Asset>& Assets();

/// The file called `name`, or null.
const Asset* FindAsset(std::string_view name);

/// The file called `name`; throws Error if it is not embedded (a build defect).
std::string_view AssetData(std::string_view name);

/// The HTTP content type for a file name's extension (html, css, js, json, png, csv, ply, ...).
std::string ContentTypeFor(std::string_view name);

}  // namespace povscan::web
