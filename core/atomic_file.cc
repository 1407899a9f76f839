#include "core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace povscan {
namespace fs = std::filesystem;

namespace {
constexpr char kPrefix[] = ".tmp-";
}  // namespace

fs::path TemporaryTwin(const fs::path& file) {
  return file.parent_path() /
         (kPrefix + file.filename().string() + "-" + std::to_string(::getpid()));
}

bool IsTemporaryName(const std::string& filename) { return filename.rfind(kPrefix, 0) == 0; }

void WriteFileAtomically(const fs::path& file, std::string_view bytes) {
  StagedFile f(file);
  f.Write(bytes);
  f.Close();
}

StagedFile::StagedFile(fs::path file) : file_(std::move(file)), tmp_(TemporaryTwin(file_)) {
  out_ = std::fopen(tmp_.c_str(), "wb");
  POVSCAN_THROW_UNLESS(out_, file_.string(), "cannot write file: ", std::strerror(errno));
}

StagedFile::~StagedFile() {
  if (!out_) return;
  std::fclose(out_);
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void StagedFile::Write(std::string_view bytes) { Write(bytes.data(), bytes.size()); }

void StagedFile::Write(const void* data, size_t n) {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "file already closed");
  POVSCAN_THROW_UNLESS(std::fwrite(data, 1, n, out_) == n,
                       file_.string(),
                       "cannot write file (disk full?): ",
                       std::strerror(errno));
}

void StagedFile::Close() {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "file already closed");
  const bool written = std::fflush(out_) == 0 && !std::ferror(out_);
  const int err = errno;
  const bool closed = std::fclose(out_) == 0;
  out_ = nullptr;
  std::error_code ec;
  if (written && closed) fs::rename(tmp_, file_, ec);
  if (written && closed && !ec) return;
  std::error_code ignored;
  fs::remove(tmp_, ignored);
  POVSCAN_THROW_UNLESS(written && closed,
                       file_.string(),
                       "cannot write file (disk full?): ",
                       std::strerror(written ? errno : err));
  throw Error(file_.string(), Str("cannot rename ", tmp_.string(), " into place: ", ec.message()));
}

}  // namespace povscan
