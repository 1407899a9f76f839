#pragma once
// Files written so that a reader never sees half of one: the bytes go to a temporary twin beside
// the file, which is renamed over it once complete (rename(2) is atomic within a file system).
// Every module that writes a file another process or a later run may read uses this.

#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace povscan {

/// The temporary twin of `file`: a hidden `.tmp-NAME-PID` in the same folder, so that two
/// processes never share one and folder listings can skip it (IsTemporaryName).
std::filesystem::path TemporaryTwin(const std::filesystem::path& file);

/// True for a file name that TemporaryTwin makes.
bool IsTemporaryName(const std::string& filename);

/// Writes `bytes` to file's temporary twin, then renames it over `file`. Throws Error naming
/// `file` (with the system's reason) if it cannot, leaving the old file, if any, and no twin.
void WriteFileAtomically(const std::filesystem::path& file, std::string_view bytes);

/// A file written piece by piece under its temporary twin and renamed into place by Close(), so
/// that a finished-looking file is always complete.
class StagedFile {
 public:
  /// Opens `file`'s temporary twin. Throws Error naming `file`.
  explicit StagedFile(std::filesystem::path file);
  /// Removes the temporary twin if Close() was never reached.
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  /// Appends `bytes`. Throws Error naming the file if the disk refuses them.
  void Write(std::string_view bytes);
  /// Appends `n` bytes at `data`. Throws Error naming the file if the disk refuses them.
  void Write(const void* data, size_t n);
  /// Finishes the file under its name. Throws Error naming it; then no twin is left.
  void Close();
  /// The file's final name.
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_, tmp_;
  std::FILE* out_{nullptr};
};

}  // namespace povscan
