#pragma once
// STL reading, ASCII and binary. Vertices shared between facets are welded exactly.

#include <filesystem>

#include "core/scene.h"

namespace povscan {

/// Reads an STL file (ASCII `solid ... endsolid` or binary 80-byte-header form).
/// Throws Error naming the file (and line for ASCII) on malformed input.
MeshSolid ReadStl(const std::filesystem::path& file);

/// Writes a binary STL (used by tests and examples).
void WriteBinaryStl(const MeshSolid& mesh, const std::filesystem::path& file);

}  // namespace povscan
