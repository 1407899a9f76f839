#include "web/assets.h"

#include "core/error.h"

namespace povscan::web {

const Asset* FindAsset(std::string_view name) {
  for (const Asset& a : Assets())
    if (a.name == name) return &a;
  return nullptr;
}

std::string_view AssetData(std::string_view name) {
  const Asset* a = FindAsset(name);
  POVSCAN_THROW_UNLESS(a, std::string(name), "web asset not embedded in this build");
  return a->data;
}

std::string ContentTypeFor(std::string_view name) {
  const size_t dot = name.rfind('.');
  const std::string_view ext = dot == std::string_view::npos ? "" : name.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "js") return "text/javascript; charset=utf-8";
  if (ext == "json") return "application/json";
  if (ext == "png") return "image/png";
  if (ext == "tif" || ext == "tiff") return "image/tiff";
  if (ext == "csv" || ext == "md" || ext == "txt" || ext == "yaml" || ext == "pov" ||
      ext == "inc" || ext == "v2")
    return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace povscan::web
