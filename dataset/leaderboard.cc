// The leaderboard files of `povscan benchmark` (dataset/benchmark.h WriteLeaderboard).

#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "dataset/benchmark.h"

namespace povscan::dataset {

namespace fs = std::filesystem;

namespace {

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

const char* kCsvHeader =
    "entry,sha256,rank,extractor,samples,bias_px,rms_px,p99_px,false_rate,dropout_rate,rms_mm\n";

std::string Csv(const std::vector<LeaderEntry>& entries, const std::vector<LeaderRow>& rows) {
  std::ostringstream s;
  s << kCsvHeader << std::setprecision(9);
  for (const LeaderRow& r : rows) {
    std::string hash;
    for (const LeaderEntry& e : entries)
      if (e.name == r.entry) hash = e.sha256;
    s << r.entry << ',' << hash << ',' << r.rank << ',' << r.extractor << ',' << r.samples << ','
      << r.bias_px << ',' << r.rms_px << ',' << r.p99_px << ',' << r.false_rate << ','
      << r.dropout_rate << ',' << r.rms_mm << '\n';
  }
  return s.str();
}

std::string Markdown(const std::vector<LeaderEntry>& entries, const std::vector<LeaderRow>& rows) {
  std::ostringstream s;
  s << "# povscan benchmark leaderboard\n\n"
    << "Ranked within each dataset by 3D RMS, then false + dropout rate (docs/benchmark.md). Two "
       "runs compared the same data when the SHA-256 of a dataset matches.\n\n"
    << "| dataset | kind | config | images | sha256 |\n| --- | --- | --- | --- | --- |\n";
  for (const LeaderEntry& e : entries)
    s << "| " << e.name << " | " << e.kind << " | " << e.config << " | " << e.images << " | `"
      << e.sha256 << "` |\n";
  s << "\n| dataset | rank | extractor | samples | bias px | rms px | p99 px | false | dropout | "
       "rms mm |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const LeaderRow& r : rows)
    s << "| " << r.entry << " | " << r.rank << " | " << r.extractor << " | " << r.samples << " | "
      << Fixed(r.bias_px, 4) << " | " << Fixed(r.rms_px, 4) << " | " << Fixed(r.p99_px, 4) << " | "
      << Fixed(r.false_rate, 4) << " | " << Fixed(r.dropout_rate, 4) << " | " << Fixed(r.rms_mm, 4)
      << " |\n";
  return s.str();
}

nlohmann::json Json(const std::vector<LeaderEntry>& entries, const std::vector<LeaderRow>& rows) {
  nlohmann::json j;
  j["schema_version"] = 1;
  j["datasets"] = nlohmann::json::array();
  for (const LeaderEntry& e : entries)
    j["datasets"].push_back({{"name", e.name},
                             {"kind", e.kind},
                             {"config", e.config},
                             {"images", e.images},
                             {"sha256", e.sha256}});
  j["rows"] = nlohmann::json::array();
  for (const LeaderRow& r : rows)
    j["rows"].push_back({{"dataset", r.entry},
                         {"rank", r.rank},
                         {"extractor", r.extractor},
                         {"samples", r.samples},
                         {"bias_px", r.bias_px},
                         {"rms_px", r.rms_px},
                         {"p99_px", r.p99_px},
                         {"false_rate", r.false_rate},
                         {"dropout_rate", r.dropout_rate},
                         {"rms_mm", r.rms_mm}});
  return j;
}

}  // namespace

void WriteLeaderboard(const std::vector<LeaderEntry>& entries,
                      const std::vector<LeaderRow>& rows,
                      const fs::path& dir) {
  WriteFileAtomically(dir / "leaderboard.csv", Csv(entries, rows));
  WriteFileAtomically(dir / "leaderboard.json", Json(entries, rows).dump(2) + "\n");
  WriteFileAtomically(dir / "leaderboard.md", Markdown(entries, rows));
}

}  // namespace povscan::dataset
