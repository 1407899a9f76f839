#include "cloud/scan_files.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "core/error.h"

namespace povscan::cloud {
namespace fs = std::filesystem;

static_assert(std::endian::native == std::endian::little,
              "point-error files are written in the host's byte order, little-endian");

namespace {

constexpr char kProfileHeader[] = "frame,camera,column,row,valid,peak,truth_row,truth_flag";

// Splits `line` at commas into exactly `n` numbers ("nan" allowed); false if it cannot.
bool ParseRow(const std::string& line, double* out, int n) {
  const char* p = line.data();
  const char* end = p + line.size();
  for (int i = 0; i < n; ++i) {
    const char* comma = static_cast<const char*>(std::memchr(p, ',', end - p));
    const char* stop = comma ? comma : end;
    if ((i < n - 1) != (comma != nullptr)) return false;
    if (stop - p == 3 && std::strncmp(p, "nan", 3) == 0) {
      out[i] = std::numeric_limits<double>::quiet_NaN();
    } else {
      const auto r = std::from_chars(p, stop, out[i]);
      if (r.ec != std::errc() || r.ptr != stop) return false;
    }
    p = stop + 1;
  }
  return true;
}

}  // namespace

const TruthCrossing* SeenCrossing(const std::vector<TruthCrossing>& column,
                                  const image_proc::StripeSample& extracted) {
  const TruthCrossing* best = nullptr;
  for (const auto& c : column) {
    if (c.flag != TruthFlag::kValid) continue;
    if (!best || (extracted.valid && std::abs(c.v - extracted.v) < std::abs(best->v - extracted.v)))
      best = &c;
  }
  if (!best && !column.empty()) best = &column.front();
  return best;
}

ProfileCsvWriter::ProfileCsvWriter(fs::path file) : out_(std::move(file)) {
  out_.Write(std::string(kProfileHeader) + "\n");
}

void ProfileCsvWriter::Append(int frame,
                              int camera,
                              const image_proc::StripeProfile& profile,
                              const std::vector<std::vector<TruthCrossing>>& truth) {
  char line[160];
  for (size_t u = 0; u < profile.size(); ++u) {
    const auto& s = profile[u];
    const TruthCrossing* t = u < truth.size() ? SeenCrossing(truth[u], s) : nullptr;
    int n = std::snprintf(line, sizeof(line), "%d,%d,%zu,", frame, camera, u);
    n += s.valid ? std::snprintf(line + n, sizeof(line) - n, "%.5f,1,%.5f,", s.v, s.peak)
                 : std::snprintf(line + n, sizeof(line) - n, "nan,0,0,");
    n += t ? std::snprintf(line + n, sizeof(line) - n, "%.5f,%d\n", t->v, static_cast<int>(t->flag))
           : std::snprintf(line + n, sizeof(line) - n, "nan,-1\n");
    out_.Write(line, static_cast<size_t>(n));
  }
}

void ProfileCsvWriter::Close() { out_.Close(); }

std::vector<StoredProfile> ReadProfiles(const fs::path& file,
                                        const std::function<bool(int, int)>& keep) {
  std::ifstream in(file);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read file");
  std::string line;
  std::getline(in, line);
  POVSCAN_THROW_UNLESS(line == kProfileHeader,
                       file.string() + ":1",
                       "not a profile file: the header must be '",
                       kProfileHeader,
                       "'");
  std::vector<StoredProfile> out;
  double v[8];
  int last_frame = -1, last_camera = -1;
  bool kept = false;
  for (size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    POVSCAN_THROW_UNLESS(ParseRow(line, v, 8),
                         file.string() + ":" + std::to_string(n),
                         "expected 8 numbers, got '",
                         line,
                         "'");
    const int frame = static_cast<int>(v[0]), camera = static_cast<int>(v[1]);
    if (frame != last_frame || camera != last_camera) {
      last_frame = frame;
      last_camera = camera;
      kept = !keep || keep(frame, camera);
      if (kept) out.push_back({frame, camera, {}, {}, {}});
    }
    if (!kept) continue;
    StoredProfile& p = out.back();
    POVSCAN_THROW_UNLESS(static_cast<size_t>(v[2]) == p.samples.size(),
                         file.string() + ":" + std::to_string(n),
                         "column ",
                         v[2],
                         " out of order (expected ",
                         p.samples.size(),
                         ")");
    image_proc::StripeSample s;
    s.valid = v[4] != 0;
    s.v = s.valid ? v[3] : 0;
    s.peak = s.quality = v[5];
    p.samples.push_back(s);
    p.truth_row.push_back(static_cast<float>(v[6]));
    p.truth_flag.push_back(static_cast<int>(v[7]));
  }
  return out;
}

void WritePointErrors(const std::vector<double>& errors, const fs::path& file) {
  PointErrorWriter w(file);
  w.Append(errors);
  w.Close();
}

PointErrorWriter::PointErrorWriter(fs::path file) : out_(std::move(file)) {}

void PointErrorWriter::Append(const std::vector<double>& errors) {
  const std::vector<float> f(errors.begin(), errors.end());
  out_.Write(f.data(), f.size() * sizeof(float));
}

void PointErrorWriter::Close() { out_.Close(); }

std::vector<float> ReadPointErrors(const fs::path& file, size_t stride) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return {};
  const auto bytes = fs::file_size(file, ec);
  POVSCAN_THROW_UNLESS(!ec && bytes % sizeof(float) == 0,
                       file.string(),
                       "not a point-error file (size ",
                       bytes,
                       " is not a multiple of 4)");
  const size_t n = bytes / sizeof(float), k = std::max<size_t>(1, stride);
  std::vector<float> out;
  out.reserve(n / k + 1);
  std::ifstream in(file, std::ios::binary);
  std::vector<float> chunk(1 << 16);
  for (size_t i = 0; i < n;) {
    const size_t m = std::min(chunk.size(), n - i);
    in.read(reinterpret_cast<char*>(chunk.data()), static_cast<std::streamsize>(m * sizeof(float)));
    POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read file");
    for (size_t j = 0; j < m; ++j, ++i)
      if (i % k == 0) out.push_back(chunk[j]);
  }
  return out;
}

}  // namespace povscan::cloud
