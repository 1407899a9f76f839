#include "calib/calibration_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::calib {
namespace {

ProbeCalibration FromTruth(const Probe& p) {
  ProbeCalibration c;
  c.probe_id = ProbeIdentity(p);
  c.X_FP = p.X_FP;
  for (const auto& cam : p.cameras) {
    CameraCalibration cc;
    cc.name = cam.name;
    cc.width = cam.width;
    cc.height = cam.height;
    cc.K = cam.K();
    cc.distortion = {-0.1, 0.02, 1e-4, -2e-4, 0.001};
    cc.X_PC = cam.X_PC;
    c.cameras.push_back(cc);
  }
  return c;
}

TEST(CalibrationFileTest, RoundTripsAndRebuildsTheProbe) {
  const Probe p = test::PaperProbe();
  const auto file = test::TempDir("calfile") / "calibration.yaml";
  const ProbeCalibration c = FromTruth(p);
  WriteCalibration(c, file);
  const ProbeCalibration r = ReadCalibration(file);
  EXPECT_EQ(r.probe_id, c.probe_id);
  ASSERT_EQ(r.cameras.size(), 2u);
  EXPECT_TRUE(test::CompareMatrices(r.cameras[1].K, c.cameras[1].K, 1e-12));
  EXPECT_EQ(r.cameras[0].distortion.k3, 0.001);
  EXPECT_TRUE(test::CompareMatrices(r.cameras[1].X_PC.matrix(), c.cameras[1].X_PC.matrix(), 1e-12));
  // The truth as a calibration gives back the true probe's triangulation.
  ProbeCalibration exact = c;
  for (size_t k = 0; k < 2; ++k) exact.cameras[k].distortion = {};
  const Probe q = ProbeFromCalibration(p, exact, "test");
  Eigen::Vector3d a, b;
  ASSERT_TRUE(p.PixelToLaserPlane(1, 100.3, 222.7, &a));
  ASSERT_TRUE(q.PixelToLaserPlane(1, 100.3, 222.7, &b));
  EXPECT_TRUE(test::CompareMatrices(a, b, 1e-9));
  // A calibration whose tool and cameras are both off by the same motion is the same probe.
  RigidTransform M = ToTransform({0.3, -0.2, 0.5, 1, 2, 3});
  ProbeCalibration moved = exact;
  moved.X_FP = p.X_FP * M;
  for (auto& cc : moved.cameras) cc.X_PC = M.inverse() * cc.X_PC;
  moved.laser_plane_P = Eigen::Hyperplane<double, 3>(
      M.linear().transpose() * Eigen::Vector3d::UnitY(),
      (M.linear().transpose() * Eigen::Vector3d::UnitY()).dot(M.inverse().translation()) * -1);
  const Probe m = ProbeFromCalibration(p, moved, "test");
  ASSERT_TRUE(m.PixelToLaserPlane(1, 100.3, 222.7, &b));
  EXPECT_TRUE(test::CompareMatrices(a, b, 1e-9));
}

TEST(CalibrationFileTest, WrongSchemaOrProbeIsRefused) {
  const Probe p = test::PaperProbe();
  const auto dir = test::TempDir("calfile_bad");
  std::ofstream(dir / "other.yaml")
      << "%YAML:1.0\n---\nschema: \"something.else\"\nschema_version: 1\n";
  try {
    ReadCalibration(dir / "other.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a povscan probe calibration"), std::string::npos);
  }
  std::ofstream(dir / "v9.yaml")
      << "%YAML:1.0\n---\nschema: \"povscan.probe_calibration\"\nschema_version: 9\n";
  EXPECT_THROW(ReadCalibration(dir / "v9.yaml"), Error);
  std::ofstream(dir / "junk.yaml") << "not: [yaml";
  EXPECT_THROW(ReadCalibration(dir / "junk.yaml"), Error);
  EXPECT_THROW(ReadCalibration(dir / "missing.yaml"), Error);
  ProbeCalibration c = FromTruth(p);
  c.probe_id = "SN-other";
  try {
    ProbeFromCalibration(p, c, "cal.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("is for probe 'SN-other'"), std::string::npos);
  }
}

}  // namespace
}  // namespace povscan::calib
