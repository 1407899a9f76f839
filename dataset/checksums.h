#pragma once
// A dataset's identity: the SHA-256 of every file that carries its data, one `HASH  PATH` line
// each as GNU coreutils' `sha256sum` writes them, and the SHA-256 of that listing as the
// dataset's one hash. A text file is hashed by its bytes; an image (.png, .tif, .tiff) by its
// pixels, because povray's PNGs and OpenImageIO's TIFFs carry the time they were written: the
// pixel hash is that of numpy's `cv2.imread(f, cv2.IMREAD_UNCHANGED).tobytes()` (rows top to
// bottom, little-endian samples; docs/benchmark.md). The hashes come from OpenSSL's libcrypto
// (EVP), a well-kept Debian library, rather than a hand-written digest.

#include <filesystem>
#include <string>
#include <vector>

namespace povscan::dataset {

/// The SHA-256 of `text`, as 64 lowercase hex digits.
std::string Sha256Text(const std::string& text);

/// The SHA-256 of the bytes of `file`, as 64 lowercase hex digits. Throws Error naming the file if
/// it cannot be read.
std::string Sha256File(const std::filesystem::path& file);

/// The SHA-256 of the pixels of the image `file` (see the file comment). Throws Error naming the
/// file if it is no readable image.
std::string Sha256Pixels(const std::filesystem::path& file);

/// The name of a dataset's listing, written by WriteChecksums.
inline constexpr const char* kChecksumsFile = "dataset.sha256";

/// Writes `dir`/dataset.sha256: one line `HASH  PATH` per file of `files` (paths relative to
/// `dir`, sorted, each once; images by their pixels), and returns the SHA-256 of that listing.
/// Throws Error naming a file that is missing or unreadable, or a path that leaves `dir`.
std::string WriteChecksums(const std::filesystem::path& dir, std::vector<std::string> files);

}  // namespace povscan::dataset
