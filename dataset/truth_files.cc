#include "dataset/truth_files.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace povscan::dataset {
namespace fs = std::filesystem;
using Eigen::Vector3d;

int FlagCode(cloud::TruthFlag flag) { return static_cast<int>(flag); }

std::array<double, 2> IncidenceDeg(const cloud::TruthCrossing& c,
                                   const Probe& probe,
                                   int cam,
                                   const RigidTransform& X_WP) {
  const Vector3d O_W = X_WP.translation();
  const Vector3d C_W = (X_WP * probe.cameras.at(cam).X_PC).translation();
  auto angle = [&](const Vector3d& to) {
    const double cos = std::clamp(c.n_W.dot((to - c.p_W).normalized()), -1.0, 1.0);
    return RadToDeg(std::acos(cos));
  };
  return {angle(O_W), angle(C_W)};
}

namespace {

constexpr const char* kFields =
    "row,flag,x_P,y_P,z_P,x_W,y_W,z_W,nx_W,ny_W,nz_W,laser_incidence_deg,camera_incidence_deg,"
    "irradiance";

// The fields after image,frame,camera,column,<count or index> of one crossing (or none).
void WriteCrossing(std::ostream& os,
                   const cloud::TruthCrossing* c,
                   const Probe& probe,
                   int cam,
                   const RigidTransform& X_WP) {
  if (!c) {
    os << ",nan,-1";
    for (int i = 0; i < 12; ++i) os << ",nan";
    os << '\n';
    return;
  }
  const Vector3d p_P = X_WP.inverse() * c->p_W;
  const auto inc = IncidenceDeg(*c, probe, cam, X_WP);
  os << ',' << c->v << ',' << FlagCode(c->flag);
  for (const Vector3d* v : {&p_P, &c->p_W, &c->n_W})
    os << ',' << v->x() << ',' << v->y() << ',' << v->z();
  os << ',' << inc[0] << ',' << inc[1] << ',' << c->irradiance << '\n';
}

const cloud::TruthCrossing* Primary(const std::vector<cloud::TruthCrossing>& column) {
  for (const auto& c : column)
    if (c.flag == cloud::TruthFlag::kValid) return &c;
  return column.empty() ? nullptr : &column.front();
}

constexpr const char* kGhostHeader =
    "image,frame,camera,column,ghost,row,x_W,y_W,z_W,mirror_x_W,mirror_y_W,mirror_z_W,"
    "mirror_part,strength";

// ghosts.csv's rows of one image.
std::string GhostRows(const ImageEntry& im,
                      const std::vector<std::vector<cloud::GhostCrossing>>& ghosts) {
  std::ostringstream g;
  g.precision(17);
  for (size_t u = 0; u < ghosts.size() && u < static_cast<size_t>(im.width); ++u)
    for (size_t k = 0; k < ghosts[u].size(); ++k) {
      const cloud::GhostCrossing& x = ghosts[u][k];
      g << im.image << ',' << im.frame << ',' << im.camera << ',' << u << ',' << k << ',' << x.v;
      for (const Vector3d* v : {&x.p_W, &x.mirror_W})
        g << ',' << v->x() << ',' << v->y() << ',' << v->z();
      g << ',' << x.mirror_part << ',' << x.strength << '\n';
    }
  return g.str();
}

}  // namespace

TruthWriter::TruthWriter(const fs::path& dir)
    : truth_(dir / "truth.csv"), crossings_(dir / "crossings.csv"), ghosts_(dir / "ghosts.csv") {
  truth_.Write(Str("image,frame,camera,column,crossings,", kFields, "\n"));
  crossings_.Write(Str("image,frame,camera,column,crossing,", kFields, "\n"));
  ghosts_.Write(Str(kGhostHeader, "\n"));
}

void TruthWriter::Append(const ImageEntry& im,
                         const std::vector<std::vector<cloud::TruthCrossing>>& crossings,
                         const std::vector<std::vector<cloud::GhostCrossing>>& ghosts,
                         const Probe& probe,
                         const RigidTransform& X_WP) {
  std::ostringstream t, x;
  t.precision(17);
  x.precision(17);
  for (int u = 0; u < im.width; ++u) {
    const auto& column =
        u < static_cast<int>(crossings.size()) ? crossings[u] : std::vector<cloud::TruthCrossing>{};
    const std::string key = Str(im.image, ',', im.frame, ',', im.camera, ',', u, ',');
    t << key << column.size();
    WriteCrossing(t, Primary(column), probe, im.camera, X_WP);
    for (size_t k = 0; k < column.size(); ++k) {
      x << key << k;
      WriteCrossing(x, &column[k], probe, im.camera, X_WP);
    }
  }
  truth_.Write(t.str());
  crossings_.Write(x.str());
  ghosts_.Write(GhostRows(im, ghosts));
}

void TruthWriter::Close() {
  truth_.Close();
  crossings_.Close();
  ghosts_.Close();
}

namespace {

// The cells of one CSV line as numbers; false if any is not one.
bool Numbers(const std::string& line, std::vector<double>* out) {
  out->clear();
  std::istringstream ls(line);
  for (std::string cell; std::getline(ls, cell, ',');) {
    double v = 0;
    if (!ParseNumber(cell, &v)) return false;
    out->push_back(v);
  }
  return true;
}

// The index of row `where`'s image cell `x`, of `n` images. Throws Error unless one.
size_t ImageAt(double x, size_t n, const std::string& where) {
  POVSCAN_THROW_UNLESS(x >= 0 && x < n && x == std::floor(x), where, "unknown image ", x);
  return static_cast<size_t>(x);
}

// The index of row `where`'s column cell `x`, of `n` columns. Throws Error unless one.
size_t ColumnAt(double x, size_t n, const std::string& where) {
  POVSCAN_THROW_UNLESS(x >= 0 && x < n && x == std::floor(x), where, "column ", x, " out of range");
  return static_cast<size_t>(x);
}

}  // namespace

std::vector<std::vector<std::vector<cloud::TruthCrossing>>> ReadCrossings(
    const fs::path& file, const std::vector<ImageEntry>& images) {
  std::ifstream in(file);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read the truth (povscan dataset)");
  std::vector<std::vector<std::vector<cloud::TruthCrossing>>> out(images.size());
  for (size_t i = 0; i < images.size(); ++i) out[i].resize(images[i].width);
  std::string line;
  std::getline(in, line);
  POVSCAN_THROW_UNLESS(line == Str("image,frame,camera,column,crossing,", kFields),
                       file.string() + ":1",
                       "not a crossings.csv header");
  std::vector<double> v;
  for (int n = 2; std::getline(in, line); ++n) {
    const std::string where = Str(file.string(), ":", n);
    POVSCAN_THROW_UNLESS(Numbers(line, &v) && v.size() == 19, where, "malformed row");
    auto& im = out[ImageAt(v[0], images.size(), where)];
    const size_t column = ColumnAt(v[3], im.size(), where);
    POVSCAN_THROW_UNLESS(v[6] >= 0 && v[6] <= 4 && std::isfinite(v[5]), where, "bad flag or row");
    cloud::TruthCrossing c;
    c.v = v[5];
    c.flag = static_cast<cloud::TruthFlag>(static_cast<int>(v[6]));
    c.p_W = Vector3d(v[10], v[11], v[12]);
    c.n_W = Vector3d(v[13], v[14], v[15]);
    c.irradiance = v[18];
    im[column].push_back(c);
  }
  return out;
}

std::vector<std::vector<std::vector<cloud::GhostCrossing>>> ReadGhosts(
    const fs::path& file, const std::vector<ImageEntry>& images) {
  std::ifstream in(file);
  POVSCAN_THROW_UNLESS(in.good(), file.string(), "cannot read the ghosts (povscan dataset)");
  std::vector<std::vector<std::vector<cloud::GhostCrossing>>> out(images.size());
  for (size_t i = 0; i < images.size(); ++i) out[i].resize(images[i].width);
  std::string line;
  std::getline(in, line);
  POVSCAN_THROW_UNLESS(line == kGhostHeader, file.string() + ":1", "not a ghosts.csv header");
  std::vector<double> v;
  for (int n = 2; std::getline(in, line); ++n) {
    const std::string where = Str(file.string(), ":", n);
    POVSCAN_THROW_UNLESS(Numbers(line, &v) && v.size() == 14, where, "malformed row");
    POVSCAN_THROW_UNLESS(std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }),
                         where,
                         "a cell that is not finite");
    const size_t i = ImageAt(v[0], images.size(), where);
    const size_t column = ColumnAt(v[3], out[i].size(), where);
    const double height = images[i].height;
    POVSCAN_THROW_UNLESS(
        v[5] >= -0.5 && v[5] <= height - 0.5, where, "row ", v[5], " outside the image");
    POVSCAN_THROW_UNLESS(
        v[12] >= 0 && v[12] == std::floor(v[12]) && v[12] < 1e9, where, "bad mirror_part ", v[12]);
    POVSCAN_THROW_UNLESS(v[13] >= 0 && std::isfinite(v[13]), where, "bad strength ", v[13]);
    cloud::GhostCrossing g;
    g.v = v[5];
    g.p_W = Vector3d(v[6], v[7], v[8]);
    g.mirror_W = Vector3d(v[9], v[10], v[11]);
    g.mirror_part = static_cast<int>(v[12]);
    g.strength = v[13];
    out[i][column].push_back(g);
  }
  return out;
}

}  // namespace povscan::dataset
