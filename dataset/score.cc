#include "dataset/score.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "dataset/truth_files.h"

namespace povscan::dataset {
namespace fs = std::filesystem;

namespace {

// Throws Error unless `file` has `lines` lines (what `source` says it has).
void CheckLineCount(const fs::path& file, size_t lines, const std::string& source) {
  std::ifstream in(file, std::ios::binary);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  POVSCAN_THROW_UNLESS(n == lines,
                       file.string(),
                       "has ",
                       n,
                       " lines; ",
                       source,
                       " says ",
                       lines,
                       ": the dataset is not complete");
}

// The entries of a per image, per column table.
template <typename T>
size_t Count(const std::vector<std::vector<std::vector<T>>>& table) {
  size_t n = 0;
  for (const auto& image : table)
    for (const auto& column : image) n += column.size();
  return n;
}

// Throws Error unless `file` held as many `what` as dataset.yaml says.
void CheckCount(size_t held, size_t said, const fs::path& file, const char* what) {
  POVSCAN_THROW_UNLESS(held == said,
                       file.string(),
                       "holds ",
                       held,
                       " ",
                       what,
                       "; dataset.yaml says ",
                       said,
                       ": the dataset is not complete");
}

}  // namespace

DatasetTruth OpenDataset(const fs::path& dir) {
  POVSCAN_THROW_UNLESS(fs::is_directory(dir), dir.string(), "no such dataset folder");
  DatasetTruth t;
  t.manifest = ReadManifest(dir / "dataset.yaml");
  t.images = ReadImages(dir / "images.csv");
  POVSCAN_THROW_UNLESS(static_cast<int>(t.images.size()) == t.manifest.images,
                       (dir / "images.csv").string(),
                       "lists ",
                       t.images.size(),
                       " images; dataset.yaml says ",
                       t.manifest.images);
  const auto cal = calib::ReadCalibration(dir / "calibration.yaml");
  t.probe = ProbeOf(cal, t.manifest);
  for (const auto& im : t.images) {
    POVSCAN_THROW_UNLESS(im.camera < static_cast<int>(t.probe.cameras.size()),
                         (dir / "images.csv").string(),
                         "image ",
                         im.image,
                         " has camera ",
                         im.camera,
                         "; calibration.yaml has ",
                         t.probe.cameras.size());
    const auto& cam = t.probe.cameras[im.camera];
    POVSCAN_THROW_UNLESS(cam.width == im.width && cam.height == im.height,
                         (dir / "images.csv").string(),
                         "image ",
                         im.image,
                         " is not the size of camera ",
                         im.camera,
                         " in calibration.yaml");
  }
  for (const std::string& f : DatasetFiles(t.manifest.schema_version))
    POVSCAN_THROW_UNLESS(fs::is_regular_file(dir / f),
                         (dir / f).string(),
                         "missing: the dataset is not complete (dataset.yaml lists it)");
  CheckLineCount(dir / "truth.csv", t.manifest.columns + 1, "dataset.yaml key 'columns'");
  t.crossings = ReadCrossings(dir / "crossings.csv", t.images);
  CheckCount(Count(t.crossings), t.manifest.crossings, dir / "crossings.csv", "crossings");
  if (t.manifest.KnowsGhosts()) {
    t.ghosts = ReadGhosts(dir / "ghosts.csv", t.images);
    CheckCount(Count(t.ghosts), t.manifest.ghosts, dir / "ghosts.csv", "ghosts");
  }
  return t;
}

namespace {

// The columns of a profiles file's header: index of each known name, -1 if absent.
struct ProfileColumns {
  int image{-1}, column{-1}, row{-1}, valid{-1}, confidence{-1};
  size_t count{0};
};

ProfileColumns ParseHeader(const std::string& line, const std::string& where) {
  ProfileColumns h;
  std::map<std::string, int*> known{{"image", &h.image},
                                    {"column", &h.column},
                                    {"row", &h.row},
                                    {"valid", &h.valid},
                                    {"confidence", &h.confidence}};
  std::istringstream ls(line);
  for (std::string name; std::getline(ls, name, ','); ++h.count) {
    const auto it = known.find(name);
    POVSCAN_THROW_UNLESS(it != known.end(),
                         where,
                         "unknown column '",
                         name,
                         "' in the header; expected image,column,row[,valid][,confidence]");
    POVSCAN_THROW_UNLESS(*it->second < 0, where, "column '", name, "' twice in the header");
    *it->second = static_cast<int>(h.count);
  }
  POVSCAN_THROW_UNLESS(h.image >= 0 && h.column >= 0 && h.row >= 0,
                       where,
                       "the header must name image, column and row (got '",
                       line,
                       "')");
  return h;
}

// Cell `text` as a whole number in [0, n); throws at `where` naming `what` otherwise.
int Index(const std::string& text, size_t n, const std::string& where, const char* what) {
  double v = 0;
  POVSCAN_THROW_UNLESS(ParseNumber(text, &v) && std::isfinite(v) && v == std::floor(v),
                       where,
                       what,
                       " '",
                       text,
                       "' is not a whole number");
  POVSCAN_THROW_UNLESS(v >= 0 && v < static_cast<double>(n),
                       where,
                       std::string(what) == "image" ? "unknown image " : "column ",
                       text,
                       std::string(what) == "image"
                           ? Str(" (the dataset has images 0..", n - 1, ")")
                           : Str(" out of range 0..", n - 1));
  return static_cast<int>(v);
}

double Finite(const std::string& text, const std::string& where, const char* what) {
  double v = 0;
  POVSCAN_THROW_UNLESS(ParseNumber(text, &v) && std::isfinite(v),
                       where,
                       what,
                       " '",
                       text,
                       "' is not a finite number");
  return v;
}

// The cells of one CSV line (a trailing comma ends in an empty cell).
std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream ls(line);
  for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// The sample of one row whose image is `height` rows high.
image_proc::StripeSample ParseSample(const std::vector<std::string>& cells,
                                     const ProfileColumns& h,
                                     int image,
                                     int height,
                                     const std::string& where) {
  image_proc::StripeSample s;
  if (h.valid >= 0) {
    const std::string& t = cells[h.valid];
    POVSCAN_THROW_UNLESS(t == "0" || t == "1", where, "valid '", t, "' is neither 0 nor 1");
    if (t == "0") return s;
  }
  s.valid = true;
  s.v = Finite(cells[h.row], where, "row");
  POVSCAN_THROW_UNLESS(s.v >= -0.5 && s.v <= height - 0.5,
                       where,
                       "row ",
                       s.v,
                       " is outside image ",
                       image,
                       " (rows -0.5 .. ",
                       height - 0.5,
                       ")");
  if (h.confidence >= 0) s.quality = s.peak = Finite(cells[h.confidence], where, "confidence");
  return s;
}

}  // namespace

std::vector<image_proc::StripeProfile> ReadProfileFile(const fs::path& file,
                                                       const std::vector<ImageEntry>& images) {
  std::ifstream in(file);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read the profiles file");
  return ParseProfileFile(in, file.string(), images);
}

std::vector<image_proc::StripeProfile> ParseProfileFile(std::istream& in,
                                                        const std::string& name,
                                                        const std::vector<ImageEntry>& images) {
  std::string line;
  POVSCAN_THROW_UNLESS(std::getline(in, line), name + ":1", "empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const ProfileColumns h = ParseHeader(line, name + ":1");
  std::vector<image_proc::StripeProfile> out(images.size());
  std::vector<std::vector<int>> seen(images.size());  // the line that reported each column
  for (size_t i = 0; i < images.size(); ++i) {
    out[i].resize(images[i].width);
    seen[i].assign(images[i].width, 0);
  }
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = Str(name, ":", n);
    const std::vector<std::string> cells = SplitCells(line);
    POVSCAN_THROW_UNLESS(cells.size() == h.count,
                         where,
                         "malformed row: ",
                         cells.size(),
                         " cells, the header has ",
                         h.count);
    const int i = Index(cells[h.image], images.size(), where, "image");
    const int u = Index(cells[h.column], out[i].size(), where, "column");
    POVSCAN_THROW_UNLESS(!seen[i][u],
                         where,
                         "image ",
                         i,
                         " column ",
                         u,
                         " reported twice (first at line ",
                         seen[i][u],
                         ")");
    seen[i][u] = n;
    out[i][u] = ParseSample(cells, h, i, images[i].height, where);
  }
  return out;
}

std::string ProfileFileRows(int image, const image_proc::StripeProfile& profile) {
  std::ostringstream os;
  os.precision(17);
  for (size_t u = 0; u < profile.size(); ++u) {
    const auto& s = profile[u];
    if (s.valid)
      os << image << ',' << u << ',' << s.v << ",1," << s.quality << '\n';
    else
      os << image << ',' << u << ",nan,0,0\n";
  }
  return os.str();
}

void WriteProfileFile(const std::vector<image_proc::StripeProfile>& profiles,
                      const fs::path& file) {
  StagedFile f(file);
  f.Write(kProfileFileHeader);
  for (size_t i = 0; i < profiles.size(); ++i)
    f.Write(ProfileFileRows(static_cast<int>(i), profiles[i]));
  f.Close();
}

const char* FlagClassName(int k) {
  return k < 5 ? cloud::TruthFlagName(static_cast<cloud::TruthFlag>(k)) : "none";
}

namespace {

int ClassOf(const std::vector<cloud::TruthCrossing>& column) {
  for (const auto& c : column)
    if (c.flag == cloud::TruthFlag::kValid) return 0;
  return column.empty() ? 5 : static_cast<int>(column.front().flag);
}

}  // namespace

ProfileScore ScoreProfiles(const std::vector<image_proc::StripeProfile>& profiles,
                           const DatasetTruth& t,
                           const cloud::StripeScoreParams& params) {
  POVSCAN_THROW_UNLESS(profiles.size() == t.images.size(), "score", "one profile per image");
  ProfileScore s;
  s.images = profiles.size();
  s.ghosts_known = t.manifest.KnowsGhosts();
  for (size_t i = 0; i < profiles.size(); ++i) {
    const auto& prof = profiles[i];
    const auto& truth = t.crossings[i];
    const int cam = t.images[i].camera;
    s.columns += prof.size();
    s.all.Add(cloud::ScoreStripe(prof, truth, t.probe, cam, params));
    const auto* ghosts = t.ghosts.empty() ? nullptr : &t.ghosts[i];
    s.comparison.Add(cloud::CompareStripe(prof, truth, params.match_px, ghosts));
    // Per class: the same scoring with every other column blanked (no detection, no truth).
    for (int k = 0; k < kFlagClasses; ++k) {
      image_proc::StripeProfile p = prof;
      std::vector<std::vector<cloud::TruthCrossing>> x = truth;
      size_t n = 0;
      for (size_t u = 0; u < p.size(); ++u) {
        if (ClassOf(truth[u]) == k) {
          ++n;
          continue;
        }
        p[u] = {};
        x[u].clear();
      }
      s.columns_by_flag[k] += n;
      if (n) s.by_flag[k].Add(cloud::ScoreStripe(p, x, t.probe, cam, params));
    }
  }
  return s;
}

}  // namespace povscan::dataset
