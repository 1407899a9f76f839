#include "pipeline/files.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/error.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write file: ", std::strerror(errno));
  out << text;
  out.close();
  POVSCAN_THROW_UNLESS(
      !out.fail(), file.string(), "cannot write file (disk full?): ", std::strerror(errno));
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read file");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace povscan::pipeline
