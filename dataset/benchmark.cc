#include "dataset/benchmark.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/system_reason.h"
#include "core/yaml_reader.h"
#include "image_proc/image_file.h"
#include "image_proc/sensor_model.h"

namespace povscan::dataset {

namespace fs = std::filesystem;

namespace {

// An entry's name becomes a folder: letters, digits, '_' and '-', at most 64.
void CheckName(const YamlNode& node, const std::string& name, std::set<std::string>* seen) {
  const bool ok = !name.empty() && name.size() <= 64 &&
                  std::all_of(name.begin(), name.end(), [](unsigned char c) {
                    return std::isalnum(c) || c == '_' || c == '-';
                  });
  POVSCAN_THROW_UNLESS(
      ok, node.Source(), "'", name, "' is no entry name (1 to 64 letters, digits, '_' or '-')");
  POVSCAN_THROW_UNLESS(seen->insert(name).second, node.Source(), "entry '", name, "' twice");
}

BenchmarkEntry LoadEntry(const YamlNode& node, bool scan, std::set<std::string>* seen) {
  YamlMap m(node);
  BenchmarkEntry e;
  const YamlNode name = m.Need("name");
  e.name = name.AsString();
  CheckName(name, e.name, seen);
  const YamlNode config = m.Need("config");
  e.config = fs::absolute(config.AsPath()).lexically_normal();
  std::error_code ec;
  POVSCAN_THROW_UNLESS(fs::is_regular_file(e.config, ec),
                       config.Source(),
                       "no such file ",
                       e.config,
                       SystemReason(ec));
  if (scan && m.Has("max_frames")) {
    int n = 0;
    m.Get("max_frames", &n, Between(1, 1e6));
    e.max_frames = n;
  }
  m.Finish();
  return e;
}

}  // namespace

BenchmarkSuite LoadBenchmarkSuite(const fs::path& file) {
  BenchmarkSuite s;
  s.file = fs::absolute(file);
  const YamlNode root = LoadYamlFile(s.file);
  YamlMap top(root);
  const YamlNode b = top.Need("benchmark");
  top.Finish();
  YamlMap m(b);
  std::set<std::string> seen;
  if (auto e = m.Maybe("extractors")) {
    std::set<std::string> names;
    for (const YamlNode& n : e->Elements()) {
      s.extractors.push_back(
          image_proc::ParseExtractor(n.AsString(), n.Source(), s.file.parent_path()));
      POVSCAN_THROW_UNLESS(names.insert(image_proc::ExtractorName(s.extractors.back())).second,
                           n.Source(),
                           "extractor '",
                           n.AsString(),
                           "' twice");
    }
    POVSCAN_THROW_UNLESS(!s.extractors.empty(), e->Source(), "names no extractor");
  } else {
    for (const auto method : image_proc::AllMethods()) s.extractors.push_back({method, ""});
  }
  if (auto p = m.Maybe("planar")) s.planar = LoadEntry(*p, false, &seen);
  if (auto sc = m.Maybe("scans"))
    for (const YamlNode& n : sc->Elements()) s.scans.push_back(LoadEntry(n, true, &seen));
  m.Finish();
  POVSCAN_THROW_UNLESS(
      s.planar || !s.scans.empty(), b.Source(), "the suite has neither `planar` nor `scans`");
  return s;
}

LeaderRow RowFromScore(const std::string& entry,
                       const std::string& extractor,
                       const cloud::StripeScore& score) {
  LeaderRow r;
  static_cast<cloud::StripeFigures&>(r) = cloud::FiguresOf(score);
  r.entry = entry;
  r.extractor = extractor;
  return r;
}

LeaderRow PoolConditions(const std::string& entry,
                         const std::string& extractor,
                         const std::vector<LeaderRow>& conditions) {
  POVSCAN_THROW_UNLESS(!conditions.empty(), entry, "no condition to pool for ", extractor);
  LeaderRow r;
  r.entry = entry;
  r.extractor = extractor;
  double sum_bias = 0, sum_sq_px = 0, sum_sq_mm = 0;
  for (const LeaderRow& c : conditions) {
    const double n = static_cast<double>(c.samples);
    r.samples += c.samples;
    sum_bias += n * c.bias_px;
    sum_sq_px += n * c.rms_px * c.rms_px;
    sum_sq_mm += n * c.rms_mm * c.rms_mm;
    r.p99_px = std::max(r.p99_px, c.p99_px);
    r.false_rate += c.false_rate / static_cast<double>(conditions.size());
    r.dropout_rate += c.dropout_rate / static_cast<double>(conditions.size());
  }
  if (r.samples > 0) {
    const double n = static_cast<double>(r.samples);
    r.bias_px = sum_bias / n;
    r.rms_px = std::sqrt(sum_sq_px / n);
    r.rms_mm = std::sqrt(sum_sq_mm / n);
  }
  return r;
}

void RankRows(std::vector<LeaderRow>* rows) {
  auto better = [](const LeaderRow& a, const LeaderRow& b) {
    if ((a.samples > 0) != (b.samples > 0)) return a.samples > 0;
    if (a.rms_mm != b.rms_mm) return a.rms_mm < b.rms_mm;
    const double fa = a.false_rate + a.dropout_rate, fb = b.false_rate + b.dropout_rate;
    if (fa != fb) return fa < fb;
    return a.rms_px < b.rms_px;
  };
  // Entries keep the order of their first row; within one, best first.
  std::vector<std::string> order;
  for (const LeaderRow& r : *rows)
    if (std::find(order.begin(), order.end(), r.entry) == order.end()) order.push_back(r.entry);
  std::stable_sort(rows->begin(), rows->end(), [&](const LeaderRow& a, const LeaderRow& b) {
    if (a.entry != b.entry)
      return std::find(order.begin(), order.end(), a.entry) <
             std::find(order.begin(), order.end(), b.entry);
    return better(a, b);
  });
  for (size_t i = 0; i < rows->size(); ++i)
    (*rows)[i].rank =
        (i > 0 && (*rows)[i - 1].entry == (*rows)[i].entry) ? (*rows)[i - 1].rank + 1 : 1;
}

std::vector<image_proc::StripeProfile> ExtractDataset(const fs::path& dir,
                                                      const DatasetTruth& truth,
                                                      const image_proc::ExtractorParams& params) {
  std::vector<image_proc::StripeProfile> profiles;
  for (const ImageEntry& im : truth.images) {
    const bool digital = !im.digital.empty();
    const fs::path file = dir / (digital ? im.digital : im.render);
    cv::Mat pixels;
    if (digital) {
      int bits = 0;
      const cv::Mat dn = image_proc::ReadDigitalImage(file, &bits);
      POVSCAN_THROW_UNLESS(bits == truth.manifest.bit_depth,
                           file.string(),
                           "the image has ",
                           bits,
                           " bits but dataset.yaml says ",
                           truth.manifest.bit_depth);
      pixels = image_proc::NormalizeDigital(dn, bits);
    } else {
      pixels = image_proc::ToFloatImage(image_proc::ReadImageFile(file));
    }
    POVSCAN_THROW_UNLESS(pixels.cols == im.width && pixels.rows == im.height,
                         file.string(),
                         "the image is ",
                         pixels.cols,
                         " x ",
                         pixels.rows,
                         " px but images.csv says ",
                         im.width,
                         " x ",
                         im.height);
    profiles.push_back(
        image_proc::ExtractStripe(pixels, params, im.first_row, im.last_row, file.string()));
  }
  return profiles;
}

std::vector<std::string> DatasetDataFiles(const std::vector<ImageEntry>& images, int version) {
  std::vector<std::string> files;
  for (const std::string& f : DatasetFiles(version))
    if (f != "extractor_profiles.csv") files.push_back(f);
  for (const ImageEntry& im : images) {
    files.push_back(im.render);
    if (!im.digital.empty()) files.push_back(im.digital);
  }
  return files;
}

}  // namespace povscan::dataset
