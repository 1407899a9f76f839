#pragma once
// STL reading, ASCII and binary. Vertices shared between facets are welded exactly.

#include <filesystem>
#include <string>

#include "core/scene.h"

namespace povscan {

/// Reads an STL file (ASCII `solid ... endsolid` or binary 80-byte-header form).
/// Throws Error naming the file (and line for ASCII) on malformed input.
MeshSolid ReadStl(const std::filesystem::path& file);

/// Parses STL bytes already in memory; `name` stands for the file in messages.
MeshSolid ParseStl(const std::string& data, const std::string& name);

/// Writes a binary STL (used by tests and examples).
void WriteBinaryStl(const MeshSolid& mesh, const std::filesystem::path& file);

}  // namespace povscan
