#include "scene_gen/provenance.h"

#include <sstream>

#include "core/error.h"

namespace povscan::scene_gen {

namespace {

// Splits povray's options into the rows (+SR, +ER) and the rest.
void SplitRows(const std::string& settings, std::string* rest, std::string* rows) {
  std::istringstream in(settings);
  for (std::string a; in >> a;) {
    const bool row = a.rfind("+SR", 0) == 0 || a.rfind("+ER", 0) == 0;
    std::string& to = row ? *rows : *rest;
    to += (to.empty() ? "" : " ") + a;
  }
}

}  // namespace

ImageProvenance ParseProvenance(const std::string& text, const std::string& file) {
  ImageProvenance p;
  std::istringstream in(text);
  std::getline(in, p.key);
  std::string settings;
  bool seen[3] = {false, false, false};
  for (std::string line; std::getline(in, line);) {
    const char* labels[3] = {"povray: ", "templates: ", "settings: "};
    std::string* to[3] = {&p.povray, &p.templates, &settings};
    for (int i = 0; i < 3; ++i)
      if (line.rfind(labels[i], 0) == 0) {
        *to[i] = line.substr(std::string(labels[i]).size());
        seen[i] = true;
      }
  }
  POVSCAN_THROW_UNLESS(!p.key.empty() && seen[0] && seen[1] && seen[2],
                       file,
                       "not a provenance record (expected a key line, then 'povray:', "
                       "'templates:' and 'settings:' lines); render the image again");
  SplitRows(settings, &p.settings, &p.rows);
  return p;
}

std::optional<std::string> ProvenanceDifference(const ImageProvenance& a,
                                                const ImageProvenance& b) {
  if (a.povray != b.povray) return Str("POV-Ray '", a.povray, "' against '", b.povray, "'");
  if (a.templates != b.templates)
    return Str(
        "templates hash ", a.templates, " against ", b.templates, " (the .inc files differ)");
  if (a.settings != b.settings)
    return Str("render settings '", a.settings, "' against '", b.settings, "'");
  return std::nullopt;
}

}  // namespace povscan::scene_gen
