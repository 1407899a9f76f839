#include "core/work_limits.h"

#include <cmath>

#include "core/error.h"

namespace povscan {

const std::vector<WorkKind>& AllWorkKinds() {
  static const std::vector<WorkKind> kAll = {WorkKind::kFrames,
                                             WorkKind::kRenders,
                                             WorkKind::kPasses,
                                             WorkKind::kPathSamples,
                                             WorkKind::kGridCells,
                                             WorkKind::kCandidates,
                                             WorkKind::kCoverCells,
                                             WorkKind::kRayCasts,
                                             WorkKind::kExtractions};
  return kAll;
}

const char* WorkKindName(WorkKind kind) {
  switch (kind) {
    case WorkKind::kFrames:
      return "frames";
    case WorkKind::kRenders:
      return "renders";
    case WorkKind::kPasses:
      return "passes";
    case WorkKind::kPathSamples:
      return "path_samples";
    case WorkKind::kGridCells:
      return "grid_cells";
    case WorkKind::kCandidates:
      return "candidates";
    case WorkKind::kCoverCells:
      return "cover_cells";
    case WorkKind::kRayCasts:
      return "ray_casts";
    case WorkKind::kExtractions:
      return "extractions";
  }
  return "?";
}

const char* WorkKindUnit(WorkKind kind) {
  switch (kind) {
    case WorkKind::kFrames:
      return "laser frames";
    case WorkKind::kRenders:
      return "images to render";
    case WorkKind::kPasses:
      return "passes";
    case WorkKind::kPathSamples:
      return "poses along the path";
    case WorkKind::kGridCells:
      return "grid cells";
    case WorkKind::kCandidates:
      return "candidate passes";
    case WorkKind::kCoverCells:
      return "cells in the cover search (candidates x grid cells)";
    case WorkKind::kRayCasts:
      return "ray casts";
    case WorkKind::kExtractions:
      return "stripe extractions (validation conditions x extractors x repeats)";
  }
  return "?";
}

double WorkLimits::Of(WorkKind kind) const { return const_cast<WorkLimits*>(this)->Of(kind); }

double& WorkLimits::Of(WorkKind kind) {
  switch (kind) {
    case WorkKind::kFrames:
      return frames;
    case WorkKind::kRenders:
      return renders;
    case WorkKind::kPasses:
      return passes;
    case WorkKind::kPathSamples:
      return path_samples;
    case WorkKind::kGridCells:
      return grid_cells;
    case WorkKind::kCandidates:
      return candidates;
    case WorkKind::kCoverCells:
      return cover_cells;
    case WorkKind::kRayCasts:
      return ray_casts;
    case WorkKind::kExtractions:
      return extractions;
  }
  return frames;
}

void ParseWorkLimit(const std::string& text, const std::string& flag, WorkLimits* limits) {
  const size_t eq = text.find('=');
  std::string names;
  for (WorkKind k : AllWorkKinds())
    names += (names.empty() ? "" : " | ") + std::string(WorkKindName(k));
  POVSCAN_THROW_UNLESS(
      eq != std::string::npos, flag, "expected KIND=N, got '", text, "'; KIND is one of ", names);
  const std::string name = text.substr(0, eq), value = text.substr(eq + 1);
  double v = 0;
  POVSCAN_THROW_UNLESS(ParseNumber(value, &v) && std::isfinite(v) && v > 0,
                       flag,
                       "limit '",
                       value,
                       "' for ",
                       name,
                       " is not a positive finite number");
  for (WorkKind k : AllWorkKinds())
    if (name == WorkKindName(k)) {
      limits->Of(k) = v;
      return;
    }
  throw Error(flag, Str("unknown limit '", name, "'; expected one of ", names));
}

KeySources::KeySources(const YamlNode& root) : file_(root.file().string()) {
  Add(root.raw(), root.key_path(), 0);
}

void KeySources::Add(const YAML::Node& node, const std::string& path, int depth) {
  // Keys below a few levels never drive a plan's size; the cap also bounds hostile nesting.
  // Aliases can make a short text a huge tree; the entry cap bounds the walk too.
  constexpr int kMaxDepth = 6;
  constexpr size_t kMaxEntries = 4096;
  if (depth > kMaxDepth || at_.size() >= kMaxEntries) return;
  if (!path.empty()) at_[path] = YamlNode(node, file_, path).Source();
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;
      const std::string key = kv.first.Scalar();
      Add(kv.second, path.empty() ? key : path + "." + key, depth + 1);
    }
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size(); ++i) Add(node[i], Str(path, "[", i, "]"), depth + 1);
  }
}

std::string KeySources::Of(const std::string& key_path) const {
  const auto it = at_.find(key_path);
  if (it != at_.end()) return it->second;
  return file_.empty() ? Str("key '", key_path, "' (default)")
                       : Str(file_, " key '", key_path, "' (default)");
}

bool WithinLimit(const WorkLimits& limits, WorkKind kind, double predicted) {
  return predicted <= limits.Of(kind);  // false for NaN
}

void CheckWork(const WorkBudget& budget, WorkKind kind, double predicted, const std::string& key) {
  if (WithinLimit(budget.limits, kind, predicted)) return;
  std::ostringstream count;
  count.precision(3);
  count << predicted;
  throw Error(budget.sources.Of(key),
              Str("the plan needs ",
                  count.str(),
                  " ",
                  WorkKindUnit(kind),
                  ", more than the limit of ",
                  budget.limits.Of(kind),
                  " (raise it with --limit ",
                  WorkKindName(kind),
                  "=N)"));
}

}  // namespace povscan
