#pragma once
// Writing a dataset's files so that a reader never sees half of one.

#include <cstdio>
#include <filesystem>
#include <string>

namespace povscan::dataset {

/// Writes `text` to a temporary file beside `file`, then renames it. Throws Error naming `file`.
void WriteAtomically(const std::filesystem::path& file, const std::string& text);

/// A text file written line by line under a temporary name, renamed into place by Close().
class StagedFile {
 public:
  /// Opens `file`'s temporary twin. Throws Error naming `file`.
  explicit StagedFile(std::filesystem::path file);
  /// Removes the temporary file if Close() was never reached.
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  /// Appends `text`. Throws Error naming the file if the disk refuses it.
  void Write(const std::string& text);
  /// Finishes the file under its name. Throws Error naming it.
  void Close();

 private:
  std::filesystem::path file_, tmp_;
  std::FILE* out_{nullptr};
};

}  // namespace povscan::dataset
