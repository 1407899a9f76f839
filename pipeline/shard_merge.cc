#include "pipeline/shard_merge.h"

#include <algorithm>
#include <map>
#include <sstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "pipeline/files.h"
#include "scene_gen/provenance.h"
#include "scene_gen/shard.h"

namespace povscan::pipeline {
namespace fs = std::filesystem;

namespace {

struct Shard {
  fs::path dir;
  ScanSession session;
};

// Reads every folder's session: each must be a fully rendered shard.
std::vector<Shard> ReadShards(const std::vector<fs::path>& dirs) {
  std::vector<Shard> shards;
  for (const auto& d : dirs) {
    Shard s{d, ReadSession(d)};
    POVSCAN_THROW_UNLESS(s.session.shard,
                         d.string(),
                         "is not a shard folder (its session.json has no 'shard'); render shards "
                         "with 'povscan render CONFIG -o DIR --shard K/N'");
    POVSCAN_THROW_UNLESS(s.session.status == "rendered",
                         d.string(),
                         "shard ",
                         s.session.shard->Name(),
                         " has not finished rendering (status '",
                         s.session.status,
                         "'); rerun its render, which resumes");
    shards.push_back(std::move(s));
  }
  return shards;
}

// Shards 0..N-1 of one split, each once, all of the same plan; sorted by index.
void CheckShards(std::vector<Shard>* shards) {
  std::vector<scene_gen::ShardSpec> specs;
  std::vector<std::string> names;
  for (const auto& s : *shards) {
    specs.push_back(*s.session.shard);
    names.push_back(s.dir.string());
  }
  scene_gen::CheckShardCover(specs, names);
  std::sort(shards->begin(), shards->end(), [](const Shard& a, const Shard& b) {
    return a.session.shard->index < b.session.shard->index;
  });
  const Shard& first = shards->front();
  for (const auto& s : *shards) {
    const std::string diff = PlanDifference(first.session, s.session);
    POVSCAN_THROW_UNLESS(diff.empty(),
                         s.dir.string(),
                         "shard ",
                         s.session.shard->Name(),
                         " was planned differently from ",
                         first.dir.string(),
                         " (session.json '",
                         diff,
                         "' differs): render every shard from the same scene file and flags");
  }
}

// One merged image and the shard folder it comes from.
struct MergedImage {
  SessionImage image;
  const Shard* from;
};

// Every image of the scan exactly once, frame-major and camera-minor.
std::vector<MergedImage> CollectImages(const std::vector<Shard>& shards) {
  const ScanSession& s0 = shards.front().session;
  const size_t cameras = s0.window.rows.size();
  std::map<std::pair<int, int>, MergedImage> by_key;
  for (const auto& sh : shards)
    for (const auto& im : sh.session.images) {
      auto [it, fresh] = by_key.emplace(std::make_pair(im.frame, im.camera), MergedImage{im, &sh});
      POVSCAN_THROW_UNLESS(fresh,
                           (sh.dir / im.file).string(),
                           "frame ",
                           im.frame,
                           " camera ",
                           im.camera,
                           " is in two shards (also ",
                           it->second.from->dir.string(),
                           ")");
    }
  for (size_t f = 0; f < s0.frames.size(); ++f)
    for (size_t c = 0; c < cameras; ++c)
      POVSCAN_THROW_UNLESS(by_key.count({static_cast<int>(f), static_cast<int>(c)}),
                           "merge",
                           "frame ",
                           f,
                           " camera ",
                           c,
                           " is in no shard folder");
  std::vector<MergedImage> all;
  for (auto& [key, m] : by_key) all.push_back(m);
  return all;
}

// Every image present, with a provenance equal to the first image's (POV-Ray, templates,
// settings).
void CheckProvenance(const std::vector<MergedImage>& images) {
  std::optional<scene_gen::ImageProvenance> ref;
  fs::path ref_file;
  for (const auto& m : images) {
    const fs::path file = m.from->dir / m.image.file;
    const fs::path key = file.string() + ".key";
    POVSCAN_THROW_UNLESS(fs::exists(file), file.string(), "missing; rerun its shard's render");
    POVSCAN_THROW_UNLESS(fs::exists(key),
                         key.string(),
                         "missing: the image has no provenance; rerun its shard's render");
    const auto p = scene_gen::ParseProvenance(ReadText(key), key.string());
    if (!ref) {
      ref = p;
      ref_file = file;
      continue;
    }
    if (const auto diff = scene_gen::ProvenanceDifference(p, *ref))
      throw Error(file.string(),
                  Str("rendered differently from ",
                      ref_file.string(),
                      ": ",
                      *diff,
                      "; images of different provenance are not mixed (render that shard "
                      "again where the others were rendered)"));
  }
}

// `to` as a hard link to `from` (a copy across file systems). Returns true if it copied.
bool LinkOrCopy(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::remove(to, ec);
  fs::create_hard_link(from, to, ec);
  if (!ec) return false;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing, ec);
  POVSCAN_THROW_UNLESS(!ec, to.string(), "cannot copy ", from.string(), ": ", ec.message());
  return true;
}

// The files every shard writes alike (the plan's exports, the workpiece), from the first shard.
void CopyCommonFiles(const Shard& first, const fs::path& dir) {
  for (const char* name : {"frames.csv", "joints.csv", "scan.v2", "scenes/workpiece.inc"})
    if (fs::exists(first.dir / name)) LinkOrCopy(first.dir / name, dir / name);
}

// The render figures of the whole scan: counts and CPU summed, wall time the longest shard's.
RenderFigures CombinedRender(const std::vector<Shard>& shards) {
  RenderFigures r;
  double weighted = 0;
  for (const auto& s : shards) {
    const RenderFigures& f = s.session.render;
    r.wall_s = std::max(r.wall_s, f.wall_s);
    r.rendered += f.rendered;
    r.reused += f.reused;
    r.processes = std::max(r.processes, f.processes);
    r.cpu_s += f.cpu_s;
    r.floor_s += f.floor_s;
    r.overview_images += f.overview_images;
    weighted += f.utilisation * f.cpu_s;
  }
  r.utilisation = r.cpu_s > 0 ? weighted / r.cpu_s : 0;
  return r;
}

}  // namespace

MergeSummary MergeShards(const std::vector<fs::path>& dirs,
                         const fs::path& dir,
                         const ScanOptions& options) {
  for (const auto& d : dirs)
    POVSCAN_THROW_UNLESS(fs::weakly_canonical(d) != fs::weakly_canonical(dir),
                         "--out",
                         dir.string(),
                         " is one of the shard folders; merge into a folder of its own");
  std::vector<Shard> shards = ReadShards(dirs);
  CheckShards(&shards);
  const std::vector<MergedImage> images = CollectImages(shards);
  CheckProvenance(images);

  MergeSummary m;
  m.shards = static_cast<int>(shards.size());
  ScanSession merged = shards.front().session;
  merged.shard.reset();
  merged.images.clear();
  for (const char* sub : {"images", "scenes"}) fs::create_directories(dir / sub);
  for (const auto& im : images) {
    const fs::path& from = im.from->dir;
    m.copied += LinkOrCopy(from / im.image.file, dir / im.image.file);
    LinkOrCopy(from / (im.image.file + ".key"), dir / (im.image.file + ".key"));
    if (fs::exists(from / im.image.scene)) LinkOrCopy(from / im.image.scene, dir / im.image.scene);
    merged.images.push_back(im.image);
    ++m.images;
  }
  for (const auto& s : shards)
    if (fs::exists(s.dir / "overview")) {
      fs::create_directories(dir / "overview");
      for (const auto& e : fs::directory_iterator(s.dir / "overview"))
        if (e.is_regular_file() && !IsTemporaryName(e.path().filename().string()))
          LinkOrCopy(e.path(), dir / "overview" / e.path().filename());
    }
  CopyCommonFiles(shards.front(), dir);
  merged.render = CombinedRender(shards);
  WriteSession(merged, dir);
  m.reconstruct = ReconstructScan(dir, options);
  return m;
}

std::string MergeSummary::BriefReport(const fs::path& dir) const {
  std::ostringstream os;
  os << "merged " << shards << " shards: " << images << " images into " << dir.string() << " ("
     << (copied ? Str(copied, " copied, the rest linked") : std::string("hard links")) << ")\n"
     << reconstruct.BriefReport() << "wrote " << dir.string() << "/cloud.ply and " << dir.string()
     << "/report.json\n";
  return os.str();
}

}  // namespace povscan::pipeline
