#pragma once
// Reading and writing the small text files of an output folder, with errors that name the file.

#include <filesystem>
#include <string>

namespace povscan::pipeline {

/// Writes `text` to `file`. Throws Error naming the file if it cannot be written completely.
void WriteText(const std::filesystem::path& file, const std::string& text);

/// The whole content of `file`. Throws Error naming the file if it cannot be read.
std::string ReadText(const std::filesystem::path& file);

}  // namespace povscan::pipeline
