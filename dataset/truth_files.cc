#include "dataset/truth_files.h"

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

}  // namespace

TruthWriter::TruthWriter(const fs::path& dir)
    : truth_(dir / "truth.csv"), crossings_(dir / "crossings.csv") {
  truth_.Write(Str("image,frame,camera,column,crossings,", kFields, "\n"));
  crossings_.Write(Str("image,frame,camera,column,crossing,", kFields, "\n"));
}

void TruthWriter::Append(const ImageEntry& im,
                         const std::vector<std::vector<cloud::TruthCrossing>>& crossings,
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
}

void TruthWriter::Close() {
  truth_.Close();
  crossings_.Close();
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
    const double image = v[0], column = v[3];
    POVSCAN_THROW_UNLESS(image >= 0 && image < images.size() && image == std::floor(image),
                         where,
                         "unknown image ",
                         image);
    auto& im = out[static_cast<size_t>(image)];
    POVSCAN_THROW_UNLESS(column >= 0 && column < im.size() && column == std::floor(column),
                         where,
                         "column ",
                         column,
                         " out of range");
    POVSCAN_THROW_UNLESS(v[6] >= 0 && v[6] <= 4 && std::isfinite(v[5]), where, "bad flag or row");
    cloud::TruthCrossing c;
    c.v = v[5];
    c.flag = static_cast<cloud::TruthFlag>(static_cast<int>(v[6]));
    c.p_W = Vector3d(v[10], v[11], v[12]);
    c.n_W = Vector3d(v[13], v[14], v[15]);
    c.irradiance = v[18];
    im[static_cast<size_t>(column)].push_back(c);
  }
  return out;
}

}  // namespace povscan::dataset
