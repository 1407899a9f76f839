#include "dataset/checksums.h"

#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <memory>

#include "core/atomic_file.h"
#include "core/error.h"
#include "image_proc/image_file.h"

namespace povscan::dataset {

namespace fs = std::filesystem;

namespace {

// An EVP digest context, freed on every path out.
using DigestContext = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

DigestContext NewSha256(const std::string& what) {
  DigestContext ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  POVSCAN_THROW_UNLESS(ctx && EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) == 1,
                       what,
                       "OpenSSL could not start a SHA-256 digest");
  return ctx;
}

std::string Hex(EVP_MD_CTX* ctx, const std::string& what) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int n = 0;
  POVSCAN_THROW_UNLESS(
      EVP_DigestFinal_ex(ctx, md.data(), &n) == 1, what, "OpenSSL could not finish a SHA-256");
  static const char* kDigits = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < n; ++i) {
    hex += kDigits[md[i] >> 4];
    hex += kDigits[md[i] & 15];
  }
  return hex;
}

}  // namespace

std::string Sha256Text(const std::string& text) {
  DigestContext ctx = NewSha256("SHA-256 of a text");
  EVP_DigestUpdate(ctx.get(), text.data(), text.size());
  return Hex(ctx.get(), "SHA-256 of a text");
}

std::string Sha256File(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read the file to hash it");
  DigestContext ctx = NewSha256(file.string());
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), buffer.size());
    if (in.gcount() > 0) EVP_DigestUpdate(ctx.get(), buffer.data(), in.gcount());
  }
  POVSCAN_THROW_UNLESS(in.eof(), file.string(), "reading the file to hash it failed");
  return Hex(ctx.get(), file.string());
}

std::string Sha256Pixels(const fs::path& file) {
  cv::Mat image = image_proc::ReadImageFile(file);
  POVSCAN_THROW_UNLESS(!image.empty(), file.string(), "no readable image to hash");
  if (!image.isContinuous()) image = image.clone();
  DigestContext ctx = NewSha256(file.string());
  EVP_DigestUpdate(ctx.get(), image.data, image.total() * image.elemSize());
  return Hex(ctx.get(), file.string());
}

namespace {

bool IsImage(const fs::path& file) {
  const std::string ext = file.extension().string();
  return ext == ".png" || ext == ".tif" || ext == ".tiff";
}

}  // namespace

std::string WriteChecksums(const fs::path& dir, std::vector<std::string> files) {
  for (std::string& f : files) {
    const fs::path rel = fs::path(f).lexically_normal();
    POVSCAN_THROW_UNLESS(!rel.empty() && rel.is_relative() && *rel.begin() != "..",
                         (dir / f).string(),
                         "a dataset file must lie inside its folder");
    f = rel.generic_string();
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  std::string listing;
  for (const std::string& f : files)
    listing += (IsImage(f) ? Sha256Pixels(dir / f) : Sha256File(dir / f)) + "  " + f + "\n";
  WriteFileAtomically(dir / kChecksumsFile, listing);
  return Sha256Text(listing);
}

}  // namespace povscan::dataset
