#include "scene_gen/pov_writer.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/pov_frame.h"
#include "scene_gen/povray_runner.h"
#include "tests/test_utilities/eigen_matchers.h"
#include "tests/test_utilities/paper_probe.h"

namespace povscan::scene_gen {
namespace {

using Eigen::Vector3d;

MeshSolid BoxMesh(const Vector3d& lo, const Vector3d& hi) {
  return MakeBoxMesh(lo, Eigen::Vector3d(hi - lo).asDiagonal());
}

TEST(PovWriterTest, CameraVectorsReproduceTheOpenCvRay) {
  CameraModel c;
  c.width = 40;
  c.height = 30;
  c.fx = 50;
  c.fy = 55;
  c.cx = 18.2;
  c.cy = 16.9;
  const RigidTransform X_WC = ToTransform({1, 2, 3, 20, 150, -30});
  const PovCamera pc = MakePovCamera(c, X_WC);
  for (double u : {0.0, 7.3, 39.0})
    for (double v : {0.0, 12.5, 29.0}) {
      const Vector3d pov_dir = pc.direction + ((u + 0.5) / c.width - 0.5) * pc.right +
                               (0.5 - (v + 0.5) / c.height) * pc.up;
      const Vector3d cv_dir = PovFromWorld(Vector3d(X_WC.linear() * c.RayCamera(u, v)));
      EXPECT_TRUE(test::CompareMatrices(pov_dir.normalized(), cv_dir, 1e-12)) << u << " " << v;
    }
}

TEST(PovWriterTest, LensFacesCarryTheExactRay) {
  // What POV-Ray computes from the single-precision vertices (Mesh::Compute_Mesh_Triangle): the
  // normal (P3 - P1) x (P2 - P1), stored in single precision, and the centroid as the ray origin.
  CameraModel c;
  c.width = 40;
  c.height = 30;
  c.fx = 50;
  c.fy = 55;
  c.cx = 18.2;
  c.cy = 16.9;
  c.distortion = {-0.2, 0.05, 0.004, -0.003, 0.0};
  double worst_px = 0, worst_origin = 0;
  for (double u : {-0.5, 0.0, 7.3, 39.0, 39.5})
    for (double v : {-0.5, 0.0, 12.5, 29.0, 29.5}) {
      const auto f = LensFace(c, u, v);
      const Vector3d p1 = f[0].cast<double>(), p2 = f[1].cast<double>(), p3 = f[2].cast<double>();
      const Eigen::Vector3f n = (p3 - p1).cross(p2 - p1).normalized().cast<float>();
      const Eigen::Vector2d uv = c.ProjectCamera(n.cast<double>());
      worst_px = std::max(worst_px, (uv - Eigen::Vector2d(u, v)).norm());
      worst_origin = std::max(worst_origin, ((p1 + p2 + p3) / 3).norm());
    }
  EXPECT_LT(worst_px, 1e-4);      // px, from single precision alone
  EXPECT_LT(worst_origin, 1e-6);  // mm from the camera centre
  const std::string inc = LensMeshInclude(c, 10, 19, 2);
  EXPECT_NE(inc.find("#declare Povscan_Lens_"), std::string::npos);
  // 2 x 2 samples per pixel: 80 x 20 real faces, 80 x 20 placeholders above the window.
  EXPECT_NE(inc.find("vertex_vectors { " + std::to_string(3 + 3 * 80 * 20)), std::string::npos);
  EXPECT_NE(inc.find("face_indices { " + std::to_string(80 * 40)), std::string::npos);
}

TEST(PovWriterTest, MeshRendersLikeTheSameBox) {
  const Probe p = test::PaperProbe();
  RigidTransform X_WP = RigidTransform::Identity();
  X_WP.linear() = Vector3d(1, -1, -1).asDiagonal();
  X_WP.translation() = Vector3d(3, 1, 170);
  Workpiece box, mesh;
  box.parts.push_back(BoxSolid{{-30, -20, 0}, {30, 20, 20}});
  mesh.parts.push_back(BoxMesh({-30, -20, 0}, {30, 20, 20}));
  EXPECT_NE(WorkpieceInclude(mesh).find("mesh2"), std::string::npos);
  const auto dir = test::TempDir("mesh");
  std::vector<RenderJob> jobs;
  for (const auto& [name, w] : {std::pair{"box", &box}, std::pair{"mesh", &mesh}}) {
    RenderJob j;
    const auto sub = dir / name;
    std::filesystem::create_directories(sub);
    std::ofstream(sub / "workpiece.inc") << WorkpieceInclude(*w);
    j.scene_file = sub / "frame.pov";
    j.scene_text = FrameScene(p, 0, X_WP, 0.6, "workpiece.inc");
    j.image_file = sub / "frame.png";
    j.width = 480;
    j.height = 640;
    j.first_row = 380;
    j.last_row = 460;
    jobs.push_back(j);
  }
  RenderAll(jobs, RenderParams{});
  const cv::Mat a = cv::imread(jobs[0].image_file.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(jobs[1].image_file.string(), cv::IMREAD_UNCHANGED);
  double max_a = 0;
  cv::minMaxLoc(a, nullptr, &max_a);
  EXPECT_GT(max_a, 0.3 * 65535);  // the stripe is there
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff, nullptr, &max_diff);
  EXPECT_LT(max_diff, 0.002 * 65535);
}

}  // namespace
}  // namespace povscan::scene_gen
