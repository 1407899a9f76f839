#include "scene_gen/frame_job.h"

#include <fstream>
#include <iterator>

#include "core/error.h"
#include "scene_gen/pov_writer.h"

namespace povscan::scene_gen {
namespace fs = std::filesystem;

std::string WriteWorkpieceInclude(const Workpiece& workpiece, const fs::path& file) {
  const std::string text = WorkpieceInclude(workpiece);
  std::string old;
  if (std::ifstream in(file, std::ios::binary); in)
    old.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (old != text) {
    fs::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out << text;
    out.close();
    POVSCAN_THROW_UNLESS(!out.fail(), file.string(), "cannot write file");
  }
  return HashText(text + TemplatesKey());
}

RenderJob FrameJob(const Probe& probe,
                   int cam,
                   const RigidTransform& X_TP,
                   const Workpiece& workpiece,
                   const fs::path& scene_file,
                   const fs::path& image_file,
                   std::array<int, 2> rows,
                   const std::string& dependency_key) {
  RenderJob j;
  j.scene_file = scene_file;
  j.scene_text = FrameScene(probe, cam, X_TP, workpiece, "workpiece.inc");
  j.image_file = image_file;
  j.width = probe.cameras.at(cam).width;
  j.height = probe.cameras.at(cam).height;
  j.first_row = rows[0];
  j.last_row = rows[1];
  j.dependency_key = dependency_key;
  j.mesh_camera = probe.cameras.at(cam).distortion.Any();  // its lens include: WriteLensIncludes
  return j;
}

}  // namespace povscan::scene_gen
