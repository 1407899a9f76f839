#pragma once
// Runs the real `povray` binary: many single-threaded processes at once, each rendering a batch of
// images in POV-Ray's animation mode (a driver scene #includes frame k's scene when
// frame_number = k), only the rows asked for (+SR/+ER), with a content-keyed cache so that an
// interrupted scan resumes. Faults are caught per image: a povray that crashes, hangs (no image for
// `timeout_s`) or writes a broken image is retried once, then the run stops cleanly; SIGINT and
// SIGTERM stop it within a second (povscan::Interrupted), killing every povray child.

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
  /// Images one povray process renders in animation mode; 0 = split the work evenly over the
  /// processes, at most kMaxFramesPerProcess each.
  int frames_per_process{0};
  double timeout_s{120};  ///< A povray that writes no image for this long is killed (a hang).
  /// Render each image only over the rows its light can reach (scene_gen/light_band.h), instead of
  /// the whole window of interest. The images are identical; off renders the whole window.
  bool row_band{true};
};

/// A povray process spends most of its wall time asleep in its front end's polling loops
/// (bench/render_bench.cc measures it), so povscan runs many processes per core.
constexpr int kProcessesPerCore = 16;
/// The largest batch of images given to one povray process when frames_per_process is 0.
constexpr int kMaxFramesPerProcess = 64;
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
  /// Rows rendered, 0-based inclusive; -1 = last row. Rows outside are black. Jobs batched into
  /// one process are rendered over the union of their rows; rows outside a job's own are then
  /// blacked out (RenderStats::masked counts the images where that changed a pixel).
  int first_row{0}, last_row{-1};
  std::string dependency_key;  ///< Hash of everything the text includes (see CacheKey).
  bool display{false};  ///< A picture for people (overviews): 8-bit sRGB colour, antialiased,
                        ///< no supersampling or window of interest.
  /// The scene's camera is a lens mesh_camera (pov_writer.h LensMeshInclude). POV-Ray 3.7 traces
  /// image row r >= 1 with face row r - 1 and row 0 with face row 0 too, so such a job is rendered
  /// one row taller, with that row on top, and the row is cut off (docs/lens_distortion.md).
  bool mesh_camera{false};
};

/// What RenderAll did.
struct RenderStats {
  int rendered{0};   ///< Images rendered by povray this time.
  int reused{0};     ///< Images whose cache key matched and were kept.
  int retried{0};    ///< Images rendered again after a failed attempt.
  int processes{0};  ///< povray processes started.
  /// Images whose batch lit rows outside the image's own (blacked out before the image was kept):
  /// 0 when every job's rows bound its light.
  int masked{0};
  double wall_s{0};        ///< Wall time of the whole call.
  double child_cpu_s{0};   ///< CPU time (user + sys) of all povray processes.
  double child_wall_s{0};  ///< Sum of the povray processes' wall times.
  /// POV-Ray's own parse and trace times summed over the images (its statistics output), as it
  /// reports them: wall times, which count the waiting for a CPU when processes share the cores.
  double povray_parse_s{0}, povray_trace_s{0};
  /// The CPU-seconds POV-Ray reports beside them: the parse and trace work itself, which no
  /// process layout can avoid.
  double povray_parse_cpu_s{0}, povray_trace_cpu_s{0};
  /// Fraction of a povray process's wall time it spent on a CPU: child_cpu_s / child_wall_s.
  double Utilisation() const { return child_wall_s > 0 ? child_cpu_s / child_wall_s : 0; }
  /// POV-Ray's floor: (povray_parse_cpu_s + povray_trace_cpu_s) / cores, the wall time if every
  /// core did nothing but parse and trace.
  double FloorS(int cores) const {
    return (povray_parse_cpu_s + povray_trace_cpu_s) / std::max(1, cores);
  }
};

/// Called after each finished image with (done, total).
using ProgressFn = std::function<void(int done, int total)>;
/// Called with a job's index as soon as its image is there to read: reused from the cache (before
/// any render starts; `reused` true) or rendered, checked and renamed into place; from the thread
/// that called RenderAll. An exception thrown from it stops RenderAll, which ends its povray
/// processes and rethrows.
using ImageReadyFn = std::function<void(size_t job, bool reused)>;

/// The cache key of a job: a hash of its scene text, its dependencies, the POV-Ray version and
/// the render settings (not the paths: a moved folder keeps its cache).
std::string CacheKey(const RenderJob& job, const RenderParams& params);

/// What an image was made by, written beside it (`image.png.key`): the cache key on the first
/// line, then `povray:` (its version line), `templates:` (TemplatesKey) and `settings:` (povray's
/// render options). Images are mixed only when every line but the first agrees.
std::string Provenance(const RenderJob& job, const RenderParams& params);

/// The version line povray prints (e.g. "POV-Ray 3.7.0.10.unofficial") of the binary `params`
/// selects, run once per binary and process. Throws Error if it cannot be started.
std::string PovrayVersion(const RenderParams& params);

/// A 128-bit hex hash (two FNV-1a 64 variants) of `text`.
std::string HashText(const std::string& text);

/// The directory holding the POV-Ray templates: env POVSCAN_TEMPLATES, else the source tree's.
std::filesystem::path TemplateDir();

/// Hash of all template files' contents, part of every cache key.
std::string TemplatesKey();

/// Renders every job whose image is missing or whose provenance changed; reuses the rest. Writes
/// each scene file first. An image is written under a temporary name, checked (it decodes, with
/// the right size and type) and renamed when complete; its provenance file follows. Throws Error
/// naming the scene file if an image fails twice (povray's exit status or signal and its output,
/// a time-out, or a broken image), or naming the file a full disk refused, after stopping every
/// povray process and keeping every image finished so far. Throws Interrupted on SIGINT/SIGTERM.
RenderStats RenderAll(const std::vector<RenderJob>& jobs,
                      const RenderParams& params,
                      const ProgressFn& progress = {},
                      const ImageReadyFn& on_image = {});

}  // namespace povscan::scene_gen
