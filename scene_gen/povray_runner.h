#pragma once
// Runs the real `povray` binary: many single-threaded processes at once, only the window of
// interest (+SR/+ER), quietly, with a content-keyed cache so that an interrupted scan resumes.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/yaml_reader.h"

namespace povscan::scene_gen {

/// How images are rendered.
struct RenderParams {
  int processes{0};    ///< povray processes at once; 0 = DefaultProcesses().
  int supersample{1};  ///< k: render k x k samples per pixel on a regular grid and box-average.
  std::string antialias{"none"};  ///< POV-Ray's own AA: none | am1 | am2 (asymmetric; see docs).
  double aa_threshold{0.0};       ///< POV-Ray +A threshold when antialias != none.
  int aa_depth{3};                ///< POV-Ray +R depth when antialias != none.
  std::string povray{"povray"};   ///< The binary (env POVSCAN_POVRAY overrides when set).
  int threads{1};  ///< Render threads per povray process (+WT); 0 = povray\'s default.
};

/// A povray process spends most of its wall time asleep in its front end (bench/render_bench.cc
/// measures it), so povscan runs several processes per core.
constexpr int kProcessesPerCore = 8;
/// kProcessesPerCore times the number of cores.
int DefaultProcesses();

/// Loads `render:` parameters (unknown keys are errors).
RenderParams LoadRenderParams(const YamlNode& node);

/// One image to render.
struct RenderJob {
  std::filesystem::path scene_file;  ///< Where the .pov text is written.
  std::string scene_text;            ///< The .pov text.
  std::filesystem::path image_file;  ///< The final 16-bit grayscale PNG.
  int width{0}, height{0};           ///< Sensor size in pixels (before supersampling).
  int first_row{0}, last_row{-1};    ///< Window of interest, 0-based inclusive; -1 = last row.
  std::string dependency_key;        ///< Hash of everything the text includes (see CacheKey).
  bool display{false};  ///< A picture for people (overviews): 8-bit sRGB colour, antialiased,
                        ///< no supersampling or window of interest.
  /// The scene's camera is a lens mesh_camera (pov_writer.h LensMeshInclude). POV-Ray 3.7 traces
  /// image row r >= 1 with face row r - 1 and row 0 with face row 0 too, so such a job is rendered
  /// one row taller, with that row on top, and the row is cut off (docs/lens_distortion.md).
  bool mesh_camera{false};
};

/// What RenderAll did.
struct RenderStats {
  int rendered{0};         ///< Images rendered by povray this time.
  int reused{0};           ///< Images whose cache key matched and were kept.
  int retried{0};          ///< Renders tried again after povray's transient worker-thread time-out.
  double wall_s{0};        ///< Wall time of the whole call.
  double child_cpu_s{0};   ///< CPU time (user + sys) of all povray processes.
  double child_wall_s{0};  ///< Sum of the povray processes' wall times.
  /// Fraction of a povray process's wall time it spent on a CPU: child_cpu_s / child_wall_s.
  double Utilisation() const { return child_wall_s > 0 ? child_cpu_s / child_wall_s : 0; }
};

/// Called after each finished image with (done, total).
using ProgressFn = std::function<void(int done, int total)>;

/// The cache key of a job: a hash of its scene text, its dependencies and the render settings.
std::string CacheKey(const RenderJob& job, const RenderParams& params);

/// A 128-bit hex hash (two FNV-1a 64 variants) of `text`.
std::string HashText(const std::string& text);

/// The directory holding the POV-Ray templates: env POVSCAN_TEMPLATES, else the source tree's.
std::filesystem::path TemplateDir();

/// Hash of all template files' contents, part of every cache key.
std::string TemplatesKey();

/// Renders every job whose image is missing or whose cache key changed; reuses the rest. Writes
/// each scene file first. An image is written under a temporary name and renamed when complete.
/// Throws Error with povray's own message and the scene file's path if a render fails.
RenderStats RenderAll(const std::vector<RenderJob>& jobs,
                      const RenderParams& params,
                      const ProgressFn& progress = {});

}  // namespace povscan::scene_gen
