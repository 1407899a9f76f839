#include "dataset/text_file.h"

#include "core/error.h"

namespace povscan::dataset {
namespace fs = std::filesystem;

void WriteAtomically(const fs::path& file, const std::string& text) {
  StagedFile f(file);
  f.Write(text);
  f.Close();
}

StagedFile::StagedFile(fs::path file) : file_(std::move(file)), tmp_(file_.string() + ".part") {
  out_ = std::fopen(tmp_.c_str(), "wb");
  POVSCAN_THROW_UNLESS(out_, file_.string(), "cannot write the file");
}

StagedFile::~StagedFile() {
  if (!out_) return;
  std::fclose(out_);
  std::error_code ec;
  fs::remove(tmp_, ec);
}

void StagedFile::Write(const std::string& text) {
  POVSCAN_THROW_UNLESS(out_ && std::fwrite(text.data(), 1, text.size(), out_) == text.size(),
                       file_.string(),
                       "cannot write the file (disk full?)");
}

void StagedFile::Close() {
  POVSCAN_THROW_UNLESS(out_, file_.string(), "closed twice");
  const bool ok = std::fclose(out_) == 0;
  out_ = nullptr;
  std::error_code ec;
  if (ok) fs::rename(tmp_, file_, ec);
  if (!ok || ec) {
    fs::remove(tmp_, ec);
    throw Error(file_.string(), "cannot write the file (disk full?)");
  }
}

}  // namespace povscan::dataset
