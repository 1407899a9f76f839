// Projection agreement between POV-Ray renders and cv::projectPoints, through the real povray
// binary. A plane is painted with an emissive pattern that encodes its own world coordinates, so
// every pixel of the render says which world point its centre ray hit; cv::projectPoints must send
// that point back to the same pixel centre.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "core/pov_frame.h"
#include "core/probe.h"
#include "image_proc/stripe_extractor.h"
#include "scene_gen/pov_writer.h"
#include "scene_gen/povray_runner.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::scene_gen {
namespace {

using Eigen::Vector3d;

constexpr double kPeriod = 2.0;    // mm, fine code
constexpr double kCoarse = 400.0;  // mm, coarse code range (from -200)

std::string V(const Vector3d& p) {
  std::ostringstream os;
  os << std::setprecision(17) << '<' << p.x() << ',' << p.y() << ',' << p.z() << '>';
  return os.str();
}

// Renders the plane n.p = d coloured R = coarse(axis), G = fine(axis) seen by camera c at X_WC.
cv::Mat RenderCode(const CameraModel& c,
                   const RigidTransform& X_WC,
                   const Vector3d& n,
                   double d,
                   char axis,
                   int first_row,
                   int last_row,
                   const std::filesystem::path& dir) {
  const PovCamera pc = MakePovCamera(c, X_WC);
  const Vector3d n_pov = PovFromWorld(n);  // a reflection: normals map like points
  const Eigen::Affine3d S = PovFromFrame(RigidTransform::Identity());
  std::ostringstream os;
  os << std::setprecision(17) << "#version 3.7;\n#include \"probe.inc\"\n"
     << "global_settings { assumed_gamma 1.0 ambient_light rgb 0 }\n";
  if (c.distortion.Any()) {  // the mesh camera, as FrameScene writes it
    std::ofstream(dir / LensIncludeName(c)) << LensMeshInclude(c, first_row, last_row, 1);
    os << "#include \"" << LensIncludeName(c) << "\"\nPovscan_Mesh_Camera(Povscan_Lens_" << c.name
       << ", " << PovTransform(PovFromFrame(X_WC)) << ")\n";
  } else {
    os << "Povscan_Camera(" << V(pc.location) << ", " << V(pc.direction) << ", " << V(pc.right)
       << ", " << V(pc.up) << ")\n";
  }
  os << "plane { " << V(n_pov) << ", " << d << "\n  pigment { average pigment_map {\n"
     << "    [1 function { (" << axis << " + " << kCoarse / 2 << ") / " << kCoarse
     << " } color_map { [0 rgb 0] [1 rgb <2,0,0>] }]\n"
     << "    [1 function { mod(" << axis << " + 1000, " << kPeriod << ") / " << kPeriod
     << " } color_map { [0 rgb 0] [1 rgb <0,2,0>] }] } \n"
     << "    transform { matrix <";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) os << S.linear()(j, i) << ",";
  os << "0,0,0> } }\n  finish { ambient 0 diffuse 0 emission 1 } }\n";
  // A mesh camera is rendered one row taller, the extra row on top (povray_runner.h).
  const int pad = c.distortion.Any() ? 1 : 0;
  const auto pov = dir / (std::string("code_") + axis + ".pov");
  const auto png = dir / (std::string("code_") + axis + ".png");
  std::ofstream(pov) << os.str();
  const std::string cmd = Str("povray +I",
                              pov.string(),
                              " +O",
                              png.string(),
                              " +W",
                              c.width,
                              " +H",
                              c.height + pad,
                              " +FN16 File_Gamma=1.0 -D -V -A +WT1 +SR",
                              first_row + 1 + pad,
                              " +ER",
                              last_row + 1 + pad,
                              " +L",
                              TemplateDir().string(),
                              " +L",
                              dir.string(),
                              " > ",
                              (dir / "log.txt").string(),
                              " 2>&1");
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
  return pad ? cv::Mat(image.rowRange(pad, image.rows)) : image;
}

double Decode(const cv::Vec3w& bgr) {
  const double coarse = bgr[2] / 65535.0 * kCoarse - kCoarse / 2;
  const double fine = bgr[1] / 65535.0 * kPeriod;
  const double k = std::round((coarse + 1000 - fine) / kPeriod);
  return k * kPeriod + fine - 1000;
}

// Returns the largest pixel disagreement between the render and cv::projectPoints.
double MaxDisagreement(
    const CameraModel& c, const RigidTransform& X_WC, int first_row, int last_row, int* checked) {
  const auto dir = test::TempDir(c.name);
  const Vector3d n = Vector3d(0.3, -0.2, 1).normalized();
  const double d = n.dot(Vector3d(0, 0, 10));
  const cv::Mat ix = RenderCode(c, X_WC, n, d, 'x', first_row, last_row, dir);
  const cv::Mat iy = RenderCode(c, X_WC, n, d, 'y', first_row, last_row, dir);
  EXPECT_EQ(ix.type(), CV_16UC3);
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> pixel;
  for (int v = first_row; v <= last_row; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double x = Decode(ix.at<cv::Vec3w>(v, u)), y = Decode(iy.at<cv::Vec3w>(v, u));
      const double z = (d - n.x() * x - n.y() * y) / n.z();  // on the plane
      world.emplace_back(x, y, z);
      pixel.emplace_back(u, v);
    }
  const RigidTransform X_CW = X_WC.inverse();
  cv::Mat R, rvec, tvec, K, dist(1, 5, CV_64F);
  cv::eigen2cv(Eigen::Matrix3d(X_CW.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(X_CW.translation()), tvec);
  cv::eigen2cv(c.K(), K);
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = c.distortion.Coefficients()[i];
  std::vector<cv::Point2d> projected;
  cv::projectPoints(world, rvec, tvec, K, dist, projected);
  double worst = 0;
  for (size_t i = 0; i < world.size(); ++i)
    worst = std::max(
        {worst, std::abs(projected[i].x - pixel[i].x), std::abs(projected[i].y - pixel[i].y)});
  *checked = static_cast<int>(world.size());
  return worst;
}

TEST(ProjectionTest, ProbeCameraAgreesWithOpenCv) {
  const Probe p = test::PaperProbe();
  const RigidTransform X_WP = ToTransform({5, -3, 170, 30, 172, 10});
  int n = 0;
  const double worst = MaxDisagreement(p.cameras[0], X_WP * p.cameras[0].X_PC, 300, 331, &n);
  EXPECT_EQ(n, 480 * 32);
  EXPECT_LT(worst, 0.02) << "max disagreement " << worst << " px";
  RecordProperty("max_px", std::to_string(worst));
}

TEST(ProjectionTest, OffCentreNonSquareCameraAgrees) {
  // An asymmetric camera catches a swapped axis, a sign error or a half-pixel offset that the
  // symmetric probe camera could hide.
  CameraModel c;
  c.name = "odd";
  c.width = 64;
  c.height = 48;
  c.fx = 60;
  c.fy = 66;
  c.cx = 27.3;
  c.cy = 20.1;
  const RigidTransform X_WC = ToTransform({-4, 7, 90, -20, 165, 35});
  int n = 0;
  const double worst = MaxDisagreement(c, X_WC, 0, 47, &n);
  EXPECT_EQ(n, 64 * 48);
  EXPECT_LT(worst, 0.02) << "max disagreement " << worst << " px";
}

TEST(ProjectionTest, DistortedProbeCameraAgreesWithOpenCvOverTheWholeSensor) {
  // examples/probes/paper_probe_distorted.yaml: 3.8 px of barrel distortion at the corners,
  // rendered through the mesh camera. Every pixel of the full sensor, corners included.
  const Probe p =
      LoadProbe(LoadYamlFile(test::SourceDir() / "examples/probes/paper_probe_distorted.yaml"));
  const CameraModel& c = p.cameras[1];
  ASSERT_TRUE(c.distortion.Any());
  const RigidTransform X_WP = ToTransform({5, -3, 170, 30, 172, 10});
  int n = 0;
  const double worst = MaxDisagreement(c, X_WP * c.X_PC, 0, c.height - 1, &n);
  EXPECT_EQ(n, 480 * 640);
  EXPECT_LT(worst, 0.02) << "max disagreement " << worst << " px";
  std::cerr << "[ measured ] distorted probe camera, full sensor: max " << worst << " px\n";
}

TEST(ProjectionTest, StronglyDistortedOffCentreCameraAgrees) {
  // Strong barrel and decentring terms on an asymmetric camera: a sign error in p1/p2 or a swapped
  // axis in the mesh would show at the corners.
  CameraModel c;
  c.name = "odd_lens";
  c.width = 64;
  c.height = 48;
  c.fx = 60;
  c.fy = 66;
  c.cx = 27.3;
  c.cy = 20.1;
  c.distortion = {0.2, -0.05, 0.01, -0.008, 0.01};
  CheckDistortion(c, "test");
  const RigidTransform X_WC = ToTransform({-4, 7, 90, -20, 165, 35});
  int n = 0;
  const double worst = MaxDisagreement(c, X_WC, 0, 47, &n);
  EXPECT_EQ(n, 64 * 48);
  EXPECT_LT(worst, 0.02) << "max disagreement " << worst << " px";
  std::cerr << "[ measured ] strongly distorted camera: max " << worst << " px\n";
}

// The shift of a stripe's measured centre caused by the sampling pattern within each pixel.
// A camera looks straight down on a plane painted with an emissive Gaussian stripe whose centre
// projects to v0; the image is averaged along the stripe and located by centre of gravity.
double StripeShift(const RenderParams& rp, double v0) {
  CameraModel c;
  c.name = "aa";
  c.width = 16;
  c.height = 32;
  c.fx = c.fy = 100;
  c.cx = 7.5;
  c.cy = 15.5;
  RigidTransform X_WC = RigidTransform::Identity();
  X_WC.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // look down: z_C = -z_W
  X_WC.translation() = Vector3d(0, 0, 100);
  // v = cy + fy * y_C / z_C with y_C = -y_W, z_C = 100: y_W = -(v - cy).
  const double y0 = -(v0 - c.cy);
  const double sigma_mm = 1.5;  // = 1.5 px
  const PovCamera pc = MakePovCamera(c, X_WC);
  const Eigen::Affine3d S = PovFromFrame(RigidTransform::Identity());
  std::ostringstream os;
  os << std::setprecision(17) << "#version 3.7;\n#include \"probe.inc\"\n"
     << "global_settings { assumed_gamma 1.0 ambient_light rgb 0 }\n"
     << "Povscan_Camera(" << V(pc.location) << ", " << V(pc.direction) << ", " << V(pc.right)
     << ", " << V(pc.up) << ")\nplane { <0,1,0>, 0 pigment { function { 0.8 * exp(-pow(y - " << y0
     << ", 2) / " << 2 * sigma_mm * sigma_mm
     << ") } color_map { [0 rgb 0] [1 rgb 1] } transform { matrix <";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) os << S.linear()(j, i) << ",";
  os << "0,0,0> } } finish { ambient 0 diffuse 0 emission 1 } }\n";
  const auto dir = test::TempDir(Str(rp.antialias, rp.supersample, "_", v0));
  RenderJob job;
  job.scene_file = dir / "aa.pov";
  job.scene_text = os.str();
  job.image_file = dir / "aa.png";
  job.width = c.width;
  job.height = c.height;
  RenderAll({job}, rp);
  const cv::Mat img =
      image_proc::ToFloatImage(cv::imread(job.image_file.string(), cv::IMREAD_UNCHANGED));
  image_proc::ExtractorParams ep;
  ep.method = image_proc::ExtractorMethod::kCentreOfGravity;
  ep.cog_threshold = 0;
  ep.window_px = 10;
  double sum = 0;
  const auto prof = image_proc::ExtractStripe(img, ep);
  for (const auto& s : prof) sum += s.v;
  return sum / prof.size() - v0;
}

TEST(AntialiasTest, ScanSettingsDoNotShiftTheStripe) {
  // The scans' sampling: one ray through each pixel centre (supersample 1, no POV-Ray AA), or a
  // regular k x k grid averaged by povscan. Both are symmetric about the pixel centre.
  for (int k : {1, 2, 3}) {
    RenderParams rp;
    rp.supersample = k;
    for (double v0 : {15.0, 15.25, 15.5, 15.8}) {
      const double shift = StripeShift(rp, v0);
      EXPECT_LT(std::abs(shift), 0.01) << "supersample " << k << " v0 " << v0 << " shift " << shift;
    }
  }
}

TEST(AntialiasTest, PovrayAntialiasingWithoutJitterIsSymmetric) {
  // POV-Ray's +AM1 and +AM2 with threshold 0 and jitter off (-J) sample a grid that includes the
  // pixel's corners. The grid is symmetric about the pixel centre, so the stripe does not move
  // (docs/antialiasing.md has the numbers, and the effect on edges).
  for (const std::string method : {"am1", "am2"}) {
    RenderParams rp;
    rp.antialias = method;
    rp.aa_depth = 3;
    for (double v0 : {15.0, 15.25, 15.5, 15.8}) {
      const double shift = StripeShift(rp, v0);
      EXPECT_LT(std::abs(shift), 0.01) << method << " v0 " << v0 << " shift " << shift;
      std::cerr << "[ measured ] " << method << " v0 " << v0 << " stripe shift " << shift
                << " px\n";
    }
  }
}

}  // namespace
}  // namespace povscan::scene_gen
