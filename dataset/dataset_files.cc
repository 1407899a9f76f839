#include "dataset/dataset_files.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/system_reason.h"
#include "core/yaml_reader.h"

namespace povscan::dataset {
namespace fs = std::filesystem;

void WriteManifest(const Manifest& m, const fs::path& file) {
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap;
  y << YAML::Key << "schema" << YAML::Value << kDatasetSchema;
  y << YAML::Key << "schema_version" << YAML::Value << m.schema_version;
  y << YAML::Key << "config" << YAML::Value << m.config;
  y << YAML::Key << "extractor" << YAML::Value << m.extractor;
  y << YAML::Key << "frames" << YAML::Value << m.frames;
  y << YAML::Key << "images" << YAML::Value << m.images;
  y << YAML::Key << "cameras" << YAML::Value << YAML::Flow << m.cameras;
  y << YAML::Key << "near_mm" << YAML::Value << m.near_mm;
  y << YAML::Key << "far_mm" << YAML::Value << m.far_mm;
  y << YAML::Key << "grazing_deg" << YAML::Value << m.grazing_deg;
  y << YAML::Key << "sensor_model" << YAML::Value << m.sensor_model;
  y << YAML::Key << "bit_depth" << YAML::Value << m.bit_depth;
  y << YAML::Key << "sensor_seed" << YAML::Value << m.sensor_seed;
  y << YAML::Key << "columns" << YAML::Value << m.columns;
  y << YAML::Key << "crossings" << YAML::Value << m.crossings;
  if (m.KnowsGhosts()) y << YAML::Key << "ghosts" << YAML::Value << m.ghosts;
  y << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
  for (const std::string& f : DatasetFiles(m.schema_version))
    y << YAML::Key << fs::path(f).stem().string() << YAML::Value << f;
  y << YAML::EndMap << YAML::EndMap;
  WriteFileAtomically(
      file,
      Str("# povscan labelled dataset; every file and field: docs/dataset.md\n", y.c_str(), "\n"));
}

const std::vector<std::string>& DatasetFiles(int version) {
  static const std::vector<std::string> v1 = {"images.csv",
                                              "poses.csv",
                                              "calibration.yaml",
                                              "truth.csv",
                                              "crossings.csv",
                                              "extractor_profiles.csv"};
  static const std::vector<std::string> v2 = [] {
    std::vector<std::string> f = v1;
    f.insert(f.begin() + 5, "ghosts.csv");
    return f;
  }();
  return version >= 2 ? v2 : v1;
}

namespace {

// A count of rows: a whole number in [0, 1e15] (a larger one is no file's, and would not fit).
size_t RowCount(YamlMap& y, const std::string& key) {
  double n = 0;
  y.Require(key, &n, Between(0, 1e15));
  POVSCAN_THROW_UNLESS(n == std::floor(n), y.Need(key).Source(), "not a whole number: ", n);
  return static_cast<size_t>(n);
}

}  // namespace

Manifest ReadManifest(const fs::path& file) {
  std::error_code ec;
  POVSCAN_THROW_UNLESS(fs::exists(file, ec),
                       file.string(),
                       "no dataset manifest (povscan dataset)",
                       SystemReason(ec));
  YamlMap y(LoadYamlFile(file));
  std::string schema;
  y.Get("schema", &schema);
  POVSCAN_THROW_UNLESS(schema == kDatasetSchema,
                       file.string() + " key 'schema'",
                       "not a povscan dataset (schema '",
                       schema,
                       "', expected '",
                       kDatasetSchema,
                       "')");
  Manifest m;
  m.schema_version = y.Need("schema_version").AsInt32();
  POVSCAN_THROW_UNLESS(
      m.schema_version >= kOldestDatasetSchemaVersion && m.schema_version <= kDatasetSchemaVersion,
      y.Need("schema_version").Source(),
      "schema version ",
      m.schema_version,
      " is not one this povscan reads (",
      kOldestDatasetSchemaVersion,
      " to ",
      kDatasetSchemaVersion,
      ")");
  y.Get("config", &m.config);
  y.Get("extractor", &m.extractor);
  y.Get("frames", &m.frames, NonNegative());
  y.Get("images", &m.images, NonNegative());
  for (const auto& c : y.Need("cameras").Elements()) m.cameras.push_back(c.AsString());
  y.Require("near_mm", &m.near_mm, Positive());
  y.Require("far_mm", &m.far_mm, Positive());
  y.Get("grazing_deg", &m.grazing_deg, Between(0, 90));
  y.Get("sensor_model", &m.sensor_model);
  y.Get("bit_depth", &m.bit_depth, Between(1, 16));
  m.sensor_seed = static_cast<uint64_t>(y.Need("sensor_seed").AsInt());
  m.columns = RowCount(y, "columns");
  m.crossings = RowCount(y, "crossings");
  if (m.KnowsGhosts()) m.ghosts = RowCount(y, "ghosts");
  y.Need("files");
  y.Finish();
  return m;
}

void WriteImages(const std::vector<ImageEntry>& images, const fs::path& file) {
  std::ostringstream os;
  os << "image,frame,camera,render,digital,width,height,first_row,last_row,noise_seed\n";
  for (const auto& i : images)
    os << i.image << ',' << i.frame << ',' << i.camera << ',' << i.render << ',' << i.digital << ','
       << i.width << ',' << i.height << ',' << i.first_row << ',' << i.last_row << ','
       << i.noise_seed << '\n';
  WriteFileAtomically(file, os.str());
}

std::vector<ImageEntry> ReadImages(const fs::path& file) {
  std::vector<ImageEntry> out;
  for (const CsvRow& r : ReadCsv(file, "image,frame,camera,render,digital,width,height", 10)) {
    ImageEntry e;
    e.image = static_cast<int>(r.Number(0));
    POVSCAN_THROW_UNLESS(e.image == static_cast<int>(out.size()),
                         r.where,
                         "image ",
                         r.cells[0],
                         " out of order (expected ",
                         out.size(),
                         ")");
    e.frame = static_cast<int>(r.Number(1));
    e.camera = static_cast<int>(r.Number(2));
    e.render = r.cells[3];
    e.digital = r.cells[4];
    e.width = static_cast<int>(r.Number(5));
    e.height = static_cast<int>(r.Number(6));
    e.first_row = static_cast<int>(r.Number(7));
    e.last_row = static_cast<int>(r.Number(8));
    e.noise_seed = static_cast<uint64_t>(r.Number(9));
    POVSCAN_THROW_UNLESS(e.width > 0 && e.height > 0 && e.camera >= 0 && e.frame >= 0,
                         r.where,
                         "bad image size, camera or frame");
    out.push_back(e);
  }
  return out;
}

void WriteFrames(const std::vector<FrameEntry>& frames, const fs::path& file) {
  std::ostringstream os;
  os << "frame,time_s,pass,table_deg";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) os << ",X_WP_" << r << c;
  os << ",x_mm,y_mm,z_mm,yaw_deg,pitch_deg,roll_deg"
     << ",robot_x_mm,robot_y_mm,robot_z_mm,robot_yaw_deg,robot_pitch_deg,robot_roll_deg\n";
  os.precision(17);
  for (const auto& f : frames) {
    os << f.frame << ',' << f.time_s << ',' << f.pass << ',' << f.table_deg;
    const Eigen::Matrix4d M = f.X_WP.matrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) os << ',' << M(r, c);
    for (const VPlusLocation* l : {&f.location, &f.robot_location})
      os << ',' << l->x << ',' << l->y << ',' << l->z << ',' << l->yaw << ',' << l->pitch << ','
         << l->roll;
    os << '\n';
  }
  WriteFileAtomically(file, os.str());
}

calib::ProbeCalibration TrueCalibration(const Probe& probe) {
  calib::ProbeCalibration cal;
  cal.probe_id = ProbeIdentity(probe);
  cal.X_FP = probe.X_FP;
  cal.laser_plane_P = probe.laser_plane_P;
  for (const auto& cam : probe.cameras) {
    calib::CameraCalibration c;
    c.name = cam.name;
    c.width = cam.width;
    c.height = cam.height;
    c.K = cam.K();
    c.distortion = cam.distortion;
    c.X_PC = cam.X_PC;
    cal.cameras.push_back(c);
  }
  return cal;
}

Probe ProbeOf(const calib::ProbeCalibration& cal, const Manifest& m) {
  Probe p;
  p.near_mm = m.near_mm;
  p.far_mm = m.far_mm;
  p.X_FP = cal.X_FP;
  p.laser_plane_P = cal.laser_plane_P;
  for (const auto& c : cal.cameras) {
    CameraModel cam;
    cam.name = c.name;
    cam.width = c.width;
    cam.height = c.height;
    cam.fx = c.K(0, 0);
    cam.fy = c.K(1, 1);
    cam.cx = c.K(0, 2);
    cam.cy = c.K(1, 2);
    cam.distortion = c.distortion;
    cam.X_PC = c.X_PC;
    p.cameras.push_back(cam);
  }
  return p;
}

}  // namespace povscan::dataset
