#include "pipeline/machine_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cloud/ply_io.h"
#include "core/error.h"
#include "core/ray_caster.h"
#include "core/system_reason.h"
#include "machining/finishing.h"
#include "machining/gcode.h"
#include "machining/stock_sim.h"
#include "pipeline/scan_session.h"
#include "plot/map_plot.h"

namespace povscan::pipeline {

namespace fs = std::filesystem;
using namespace machining;
using OJson = nlohmann::ordered_json;

ScanFolder ReadScanFolder(const fs::path& dir) {
  // The folder's typed session names the scene file; the truth must be the scene that was scanned.
  const ScanSession session = ReadSession(dir);
  CheckInputsUnchanged(session);
  ScanFolder f;
  f.config = LoadSceneConfig(session.config);
  f.cloud = dir / "cloud.ply";
  std::error_code ec;
  POVSCAN_THROW_UNLESS(fs::exists(f.cloud, ec),
                       dir.string(),
                       "no cloud.ply here; reconstruct first: povscan reconstruct ",
                       dir.string(),
                       SystemReason(ec));
  f.points = cloud::ReadPly(f.cloud);
  const fs::path report = dir / "report.json";
  if (fs::exists(report)) {
    std::ifstream in(report);
    const OJson j = OJson::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("ground_truth") && j["ground_truth"].is_object()) {
      const OJson& g = j["ground_truth"];
      if (g.contains("max_mm") && g["max_mm"].is_number()) f.point_error_max_mm = g["max_mm"];
      if (g.contains("rms_mm") && g["rms_mm"].is_number()) f.point_error_rms_mm = g["rms_mm"];
    }
  }
  return f;
}

MachiningParams ResolveMachiningParams(const MachineOptions& o) {
  MachiningParams p;
  if (o.params_file) p = LoadMachiningParams(LoadYamlFile(*o.params_file));
  std::string flags;
  auto note = [&](const char* flag) { flags += (flags.empty() ? "" : ", ") + std::string(flag); };
  if (o.tool) {
    const int number = p.finishing.tool.number;
    p.finishing.tool = *o.tool;
    p.finishing.tool.number = number;
    note("--tool");
  }
  if (o.roughing_tool) {
    const int number = p.roughing.tool.number;
    p.roughing.tool = *o.roughing_tool;
    p.roughing.tool.number = number;
    note("--roughing-tool");
  }
  if (o.step_over) p.finishing.step_over = *o.step_over, note("--step-over");
  if (o.step_down) p.roughing.step_down = *o.step_down, note("--step-down");
  if (o.cell) p.depth_map.cell = *o.cell, note("--cell");
  if (o.stock_allowance) p.stock_allowance = *o.stock_allowance, note("--stock-allowance");
  if (!flags.empty()) CheckMachiningParams(p, flags);
  return p;
}

namespace {

void Progress(const MachineOptions& o, const std::string& what) {
  static const auto t0 = std::chrono::steady_clock::now();
  if (o.progress)
    std::cerr << "machine: " << std::fixed << std::setprecision(1)
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
              << " s " << what << std::endl;
}

void WriteText(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write");
}

Eigen::AlignedBox2d RegionOf(const SceneConfig& c) {
  return {c.scan.region_min, c.scan.region_max};
}

// Both operations on one surface.
struct Plans {
  RoughingResult rough;
  FinishingResult finish;
  std::vector<Pocket> finish_unreachable;  ///< Pockets the finishing tool does not fit.
};

Plans PlanBoth(const ToolSurface& surface,
               const MachiningParams& p,
               const Eigen::AlignedBox2d& region,
               double stock_top,
               double safe_z,
               int threads) {
  Plans plans;
  if (p.roughing.enabled)
    plans.rough = PlanRoughing(
        surface, p.roughing, p.stock_allowance, stock_top, safe_z, p.max_path_points, threads);
  if (p.finishing.enabled)
    plans.finish = PlanFinishing(surface, p.finishing, region, safe_z, p.max_path_points, threads);
  // The finishing tool may not fit a pocket either: look for its pockets at roughing's levels.
  if (p.finishing.enabled)
    plans.finish_unreachable = PocketsTooNarrowFor(
        surface.z, p.finishing.tool, 0, stock_top, p.roughing.step_down, threads);
  return plans;
}

// The simulation grid: cells of at most simulation.cell that divide half the finishing
// step-over, with cell centres on every raster line and on every midpoint between two.
HeightGrid SimulationGrid(const Eigen::AlignedBox2d& region,
                          const MachiningParams& p,
                          double stock_top) {
  const double half = p.finishing.step_over / 2;
  const double cell = half / std::ceil(half / p.simulation.cell - 1e-9);
  const Eigen::Vector2d size = region.sizes();
  const Eigen::Vector2d origin = region.min() - Eigen::Vector2d(cell, cell) / 2;
  const double nx = std::floor(size.x() / cell + 1e-9) + 1,
               ny = std::floor(size.y() / cell + 1e-9) + 1;
  POVSCAN_THROW_UNLESS(nx * ny <= static_cast<double>(kMaxGridCells),
                       "simulation.cell",
                       "the stock simulation needs ",
                       nx * ny,
                       " cells of ",
                       cell,
                       " mm, more than the limit of ",
                       kMaxGridCells,
                       "; use a larger simulation.cell");
  return HeightGrid::Make(origin,
                          cell,
                          static_cast<int>(nx),
                          static_cast<int>(ny),
                          static_cast<float>(stock_top),
                          "simulation.cell");
}

// Writes one program and its tool table, and has rs274 interpret it.
ProgramSummary WriteAndCheck(const Toolpath& path,
                             const std::string& title,
                             const fs::path& out,
                             const std::optional<fs::path>& rs274,
                             std::vector<Move>* interpreted) {
  ProgramSummary s;
  s.name = path.name;
  s.file = out / (path.name + ".ngc");
  s.moves = path.moves.size();
  s.feed_length_mm = path.FeedLength();
  s.rapid_length_mm = path.RapidLength();
  WriteText(s.file, WriteNgc(path, {title}));
  const fs::path table = out / (path.name + ".tbl");
  WriteText(table, ToolTable({path.tool}));
  if (!rs274) return s;
  const Interpretation run = RunRs274(*rs274, s.file, table);
  const PathCheck check = CompareWithIntended(run, path);
  s.checked = true;
  s.rs274_exit = run.exit_code;
  s.interpreted_equal = check.equal;
  s.max_deviation_mm = check.max_deviation_mm;
  s.difference = check.first_difference;
  if (check.equal) {
    // The simulation sweeps what LinuxCNC would do: rs274's moves after its initial retract.
    interpreted->assign(run.moves.begin(), run.moves.end());
    s.simulated_from_rs274 = true;
  }
  return s;
}

struct Machined {
  HeightGrid roughed, finished;
  SweepStats rough_stats, finish_stats;
};

// Sweeps the moves (rs274's when it checked them, its first being the retract from X0 Y0 Z0).
SweepStats Sweep(const Toolpath& path,
                 const std::vector<Move>& interpreted,
                 HeightGrid* stock,
                 int threads) {
  if (path.moves.empty()) return {};
  if (!interpreted.empty())
    return SweepTool({interpreted.begin() + 1, interpreted.end()},
                     path.tool,
                     interpreted.front().p,
                     stock,
                     threads);
  return SweepTool(path.moves, path.tool, path.moves.front().p, stock, threads);
}

Machined Simulate(const Plans& plans,
                  const std::vector<Move>& rough_moves,
                  const std::vector<Move>& finish_moves,
                  const HeightGrid& stock,
                  int threads) {
  Machined m;
  m.roughed = stock;
  m.rough_stats = Sweep(plans.rough.path, rough_moves, &m.roughed, threads);
  m.finished = m.roughed;
  m.finish_stats = Sweep(plans.finish.path, finish_moves, &m.finished, threads);
  return m;
}

MachinedFigures Figures(const Machined& m,
                        const HeightGrid& truth,
                        const std::vector<uint8_t>& seen,
                        const std::vector<uint8_t>& reachable,
                        const std::vector<uint8_t>& flat,
                        const MachiningParams& p) {
  MachinedFigures f;
  f.gouge = Gouges(m.finished, truth, p.simulation.gouge_tolerance);
  f.seen = Residual(m.finished, truth, seen);
  f.seen_reachable = Residual(m.finished, truth, Both(seen, reachable));
  f.scallop = CuspHeights(m.finished, Both(seen, flat), p.finishing.step_over);
  f.flat_residual = Residual(m.finished, truth, Both(seen, flat));
  f.roughing_left_mm3 = VolumeAbove(m.roughed, truth);
  f.roughing_left_mean_mm = f.roughing_left_mm3 / (truth.Size() * truth.CellArea());
  f.rapid_cuts = m.rough_stats.rapid_cuts + m.finish_stats.rapid_cuts;
  return f;
}

// A depth map of the exact geometry on the scan's grid (every cell "measured").
DepthMap TruthMap(const TrueDepth& t) {
  DepthMap m;
  m.height = t.max;
  m.count.assign(m.height.Size(), 1);
  return m;
}

// Scan- against truth-based drop points where the tool's footprint, and the guard's and a cell's
// reach around it, lies on what the scan observed.
void CompareFinishing(const FinishingResult& scan,
                      const FinishingResult& truth,
                      const DepthMap& map,
                      const MachiningParams& p,
                      MachineSummary* s) {
  const HeightGrid& g = map.height;
  const double reach = p.finishing.tool.Radius() + (p.depth_map.guard_cells + 1) * g.cell;
  const std::vector<uint8_t> observed = ObservedFootprints(map, p.depth_map.guard_cells, reach);
  std::vector<uint8_t> use(scan.cl_z.size(), 0);
  for (size_t k = 0; k < use.size(); ++k) {
    const int line = static_cast<int>(k / scan.points_per_line);
    const int m = static_cast<int>(k % scan.points_per_line);
    const double x = std::min(scan.x0 + m * scan.sample_step, scan.x1);
    const double y = scan.y0 + line * scan.step_over;
    const int i = std::clamp(g.ColumnOf(x), 0, g.nx - 1), j = std::clamp(g.RowOf(y), 0, g.ny - 1);
    use[k] = observed[g.Index(i, j)];
  }
  s->cl = CompareCutterLocations(scan, truth, use);
}

// A height grid as a map to draw (no data: NaN, drawn in the legend's grey).
plot::GridMap MapOf(const HeightGrid& g) {
  plot::GridMap m;
  m.x_min = g.origin.x();
  m.y_min = g.origin.y();
  m.cell_x = m.cell_y = g.cell;
  m.nx = g.nx;
  m.ny = g.ny;
  m.values = g.z;
  return m;
}

// The pictures: the depth map, the toolpath over it, and machined minus true.
void WritePictures(const DepthMap& map,
                   const Plans& plans,
                   const HeightGrid* residual,
                   const fs::path& out) {
  const plot::GridMap depth = MapOf(map.height);
  plot::MapSpec spec;
  spec.title = "Depth map of the scan (highest point per cell)";
  spec.scale_label = "z (mm)";
  spec.empty = plot::MapCategory{"no data", {150, 150, 150}};
  plot::WriteMapPlot(depth, spec, out / "depth_map.png");

  spec.title = "Toolpaths over the depth map";
  spec.colours = plot::MapColours::kGrey;
  const plot::Rgb finish_colour{40, 160, 40}, rough_colour{220, 30, 30};
  // Every raster line would fill the picture: draw lines at least 5 pixels apart.
  const FinishingResult& f = plans.finish;
  const double w_mm = depth.nx * depth.cell_x, h_mm = depth.ny * depth.cell_y;
  const double px_per_mm = std::min(spec.max_width / w_mm, spec.max_height / h_mm);
  const int stride = std::max(1, static_cast<int>(std::ceil(5 / (f.step_over * px_per_mm))));
  for (int k = 0; k < f.lines; k += stride) {
    const double y = f.y0 + k * f.step_over;
    spec.overlays.push_back({{{f.x0, y}, {f.x1, y}}, finish_colour, 1});
  }
  for (const auto& o : plans.rough.outlines) {
    plot::MapOverlay line{{}, rough_colour, 2};
    for (const Eigen::Vector2d& p : o) line.points.emplace_back(p.x(), p.y());
    spec.overlays.push_back(std::move(line));
  }
  spec.notes = {{stride == 1 ? std::string("finishing raster")
                             : Str("finishing raster (1 line in ", stride, ")"),
                 finish_colour},
                {"roughing offset contours", rough_colour}};
  plot::WriteMapPlot(depth, spec, out / "toolpath.png");
  if (!residual) return;

  plot::MapSpec r;
  r.title = "Machined minus true part (from the scan)";
  r.scale_label = "mm, clipped at +-0.05";
  r.empty = spec.empty;
  r.colours = plot::MapColours::kDiverging;
  r.range = std::pair(-0.05, 0.05);
  r.notes = {{"red: material left", std::nullopt}, {"blue: cut into the part", std::nullopt}};
  plot::WriteMapPlot(MapOf(*residual), r, out / "machined_minus_true.png");
}

OJson StatsJson(const ResidualStats& r) {
  return {{"cells", r.cells}, {"rms_mm", r.rms_mm}, {"mean_mm", r.mean_mm}, {"max_mm", r.max_mm}};
}

OJson ToolJson(const Tool& t) {
  return {{"tool_type", ToolTypeName(t.type)},
          {"tool_diameter", t.diameter},
          {"tool_number", t.number}};
}

OJson FiguresJson(const MachinedFigures& f, const MachineSummary& s) {
  return {{"gouge",
           {{"max_mm", f.gouge.max_mm},
            {"at", {f.gouge.at.x(), f.gouge.at.y()}},
            {"cells_over_tolerance", f.gouge.cells_over},
            {"tolerance_mm", f.gouge.tolerance_mm}}},
          {"residual_seen", StatsJson(f.seen)},
          {"residual_seen_reachable", StatsJson(f.seen_reachable)},
          {"scallop",
           {{"max_mm", f.scallop.max_mm},
            {"mean_mm", f.scallop.mean_mm},
            {"cells", f.scallop.cells},
            {"analytic_mm", s.scallop_analytic_mm},
            {"analytic_mean_mm", s.scallop_mean_analytic_mm}}},
          {"residual_flats", StatsJson(f.flat_residual)},
          {"roughing_left_mm3", f.roughing_left_mm3},
          {"roughing_left_mean_mm", f.roughing_left_mean_mm},
          {"rapid_cuts", f.rapid_cuts}};
}

struct Target {
  std::string name;
  double value{0}, limit{0};
  bool met{false};
};

std::vector<Target> Targets(const MachineSummary& s) {
  std::vector<Target> t;
  if (!s.scan_based) return t;
  const MachinedFigures& f = *s.scan_based;
  t.push_back({"deepest gouge (mm)",
               f.gouge.max_mm,
               f.gouge.tolerance_mm,
               f.gouge.max_mm <= f.gouge.tolerance_mm});
  if (s.params.finishing.tool.type == ToolType::kBall && f.scallop.cells > 0) {
    const double dev = std::abs(f.scallop.max_mm - s.scallop_analytic_mm) / s.scallop_analytic_mm;
    t.push_back({"largest scallop vs analytic (relative)", dev, 0.10, dev <= 0.10});
  }
  t.push_back({"machined RMS where seen and finishable (mm)",
               f.seen_reachable.rms_mm,
               0.05,
               f.seen_reachable.rms_mm <= 0.05});
  if (s.point_error_max_mm && s.cl.points > 0)
    t.push_back({"scan- vs truth-based cutter locations, largest distance (mm)",
                 s.cl.max_mm,
                 *s.point_error_max_mm,
                 s.cl.max_mm <= *s.point_error_max_mm});
  return t;
}

OJson ReportJson(const MachineOptions& o,
                 const ScanFolder& scan,
                 const MachineSummary& s,
                 const DepthMap& map) {
  const MachiningParams& p = s.params;
  OJson j;
  j["scan"] = {
      {"dir", o.scan_dir.string()},
      {"config", scan.config.file.string()},
      {"points", scan.points.size()},
      {"point_error_max_mm", s.point_error_max_mm ? OJson(*s.point_error_max_mm) : OJson()}};
  j["parameters"] = {
      {"stock_allowance", p.stock_allowance},
      {"stock_top_margin", p.stock_top_margin},
      {"safe_height", p.safe_height},
      {"depth_map", {{"cell", p.depth_map.cell}, {"guard_cells", p.depth_map.guard_cells}}},
      {"roughing",
       {{"enabled", p.roughing.enabled},
        {"tool", ToolJson(p.roughing.tool)},
        {"step_down", p.roughing.step_down},
        {"step_over_given", p.roughing.step_over},
        {"step_over_used", p.roughing.UsedStepOver()},
        {"feed_rate", p.roughing.feed_rate},
        {"plunge_rate", p.roughing.plunge_rate},
        {"spindle_speed", p.roughing.spindle_speed}}},
      {"finishing",
       {{"enabled", p.finishing.enabled},
        {"tool", ToolJson(p.finishing.tool)},
        {"step_over", p.finishing.step_over},
        {"sample_step", p.finishing.sample_step},
        {"feed_rate", p.finishing.feed_rate},
        {"plunge_rate", p.finishing.plunge_rate},
        {"spindle_speed", p.finishing.spindle_speed}}},
      {"simulation",
       {{"cell_given", p.simulation.cell},
        {"cell_used", s.sim_cell_mm},
        {"gouge_tolerance", p.simulation.gouge_tolerance}}}};
  j["depth_map"] = {{"cell_mm", map.height.cell},
                    {"columns", map.height.nx},
                    {"rows", map.height.ny},
                    {"hole_area_mm2", map.HoleArea()},
                    {"avoided_hole_area_mm2", s.surface.hole_area_mm2},
                    {"avoided_holes", s.surface.hole_components},
                    {"vs_truth",
                     {{"rms_mm", s.depth.rms_mm},
                      {"max_abs_mm", s.depth.max_abs_mm},
                      {"mean_mm", s.depth.mean_mm},
                      {"cells_compared", s.depth.cells_compared},
                      {"step_cells", s.depth.step_cells},
                      {"step_max_abs_mm", s.depth.step_max_abs_mm},
                      {"step_mm", s.depth.step_mm},
                      {"step_margin_mm", s.depth.margin_mm}}}};
  j["stock"] = {{"top_mm", s.stock_top_mm}, {"safe_z_mm", s.safe_z_mm}};
  OJson levels = OJson::array();
  for (const auto& l : s.levels)
    levels.push_back({{"z_mm", l.z}, {"rings", l.rings}, {"allowed_mm2", l.allowed_mm2}});
  j["roughing_levels"] = levels;
  OJson programs = OJson::array();
  for (const auto& g : s.programs)
    programs.push_back({{"name", g.name},
                        {"file", g.file.filename().string()},
                        {"moves", g.moves},
                        {"feed_length_mm", g.feed_length_mm},
                        {"rapid_length_mm", g.rapid_length_mm},
                        {"rs274",
                         {{"checked", g.checked},
                          {"exit_code", g.rs274_exit},
                          {"equal_to_intended", g.interpreted_equal},
                          {"max_deviation_mm", g.max_deviation_mm},
                          {"difference", g.difference}}},
                        {"simulated_moves", g.simulated_from_rs274 ? "rs274" : "povscan"}});
  j["programs"] = programs;
  j["unmachined"] = s.unmachined;
  if (s.scan_based) j["scan_based"] = FiguresJson(*s.scan_based, s);
  if (s.truth_based) j["truth_based"] = FiguresJson(*s.truth_based, s);
  if (s.truth_based)
    j["scan_vs_truth"] = {{"finishing_drop_points_compared", s.cl.points},
                          {"finishing_distance_max_mm", s.cl.max_mm},
                          {"finishing_distance_max_at", {s.cl.max_at.x(), s.cl.max_at.y()}},
                          {"finishing_distance_rms_mm", s.cl.rms_mm},
                          {"finishing_vertical_max_mm", s.cl.vertical_max_mm},
                          {"machined_difference_seen", StatsJson(s.scan_vs_truth_machined)},
                          {"tool_surface_error_max_mm", s.tool_surface_error_max_mm}};
  OJson targets = OJson::array();
  for (const Target& t : Targets(s))
    targets.push_back({{"name", t.name}, {"value", t.value}, {"limit", t.limit}, {"met", t.met}});
  j["targets"] = targets;
  j["seconds"] = s.seconds;
  return j;
}

std::string Num(double v, int digits = 4) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string ReportMarkdown(const MachineOptions& o, const MachineSummary& s) {
  std::ostringstream md;
  const MachiningParams& p = s.params;
  md << "# Machining report\n\nScan `" << o.scan_dir.string() << "`; finishing with a "
     << p.finishing.tool.Describe() << " at " << p.finishing.step_over
     << " mm step-over, roughing with a " << p.roughing.tool.Describe() << " at "
     << p.roughing.step_down << " mm step-down, " << p.stock_allowance
     << " mm stock allowance; depth map cells " << p.depth_map.cell << " mm, simulation cells "
     << Num(s.sim_cell_mm) << " mm.\n\n";
  md << "## Programs\n\n| program | moves | feed length (mm) | rs274 | simulated moves |\n"
     << "| --- | --- | --- | --- | --- |\n";
  for (const auto& g : s.programs)
    md << "| `" << g.file.filename().string() << "` | " << g.moves << " | "
       << Num(g.feed_length_mm, 0) << " | "
       << (g.checked ? (g.interpreted_equal ? "exit 0, moves equal to the intended path"
                                            : "DIFFERENT: " + g.difference)
                     : "not checked (rs274 not found)")
       << " | " << (g.simulated_from_rs274 ? "rs274's" : "povscan's") << " |\n";
  if (!s.unmachined.empty()) {
    md << "\n## Left unmachined\n\n";
    for (const auto& u : s.unmachined) md << "- " << u << "\n";
  }
  md << "\n## Depth map against the truth\n\n"
     << "RMS " << Num(s.depth.rms_mm) << " mm, max " << Num(s.depth.max_abs_mm) << " mm over "
     << s.depth.cells_compared << " measured cells; " << s.depth.step_cells
     << " cells at a step (true height varying by more than " << s.depth.step_mm << " mm within "
     << s.depth.margin_mm << " mm of the cell) counted apart, their largest error "
     << Num(s.depth.step_max_abs_mm) << " mm; no point in " << Num(s.depth.hole_area_mm2, 2)
     << " mm^2, avoided as holes " << Num(s.surface.hole_area_mm2, 2) << " mm^2.\n";
  if (s.scan_based && s.truth_based) {
    const MachinedFigures& a = *s.scan_based;
    const MachinedFigures& b = *s.truth_based;
    md << "\n## Machined part against the true part\n\n| figure | from the scan | from the exact "
          "geometry |\n| --- | --- | --- |\n"
       << "| deepest gouge (mm) | " << Num(a.gouge.max_mm) << " | " << Num(b.gouge.max_mm) << " |\n"
       << "| cells gouged beyond " << a.gouge.tolerance_mm << " mm | " << a.gouge.cells_over
       << " | " << b.gouge.cells_over << " |\n"
       << "| largest scallop (cusp above its grooves) on flats (mm; analytic "
       << Num(s.scallop_analytic_mm) << ") | " << Num(a.scallop.max_mm) << " | "
       << Num(b.scallop.max_mm) << " |\n"
       << "| mean cusp height on flats (mm; analytic " << Num(s.scallop_mean_analytic_mm) << ") | "
       << Num(a.scallop.mean_mm) << " | " << Num(b.scallop.mean_mm) << " |\n"
       << "| machined - true on flats: mean, max (mm) | " << Num(a.flat_residual.mean_mm) << ", "
       << Num(a.flat_residual.max_mm) << " | " << Num(b.flat_residual.mean_mm) << ", "
       << Num(b.flat_residual.max_mm) << " |\n"
       << "| RMS machined - true, seen and finishable (mm) | " << Num(a.seen_reachable.rms_mm)
       << " | " << Num(b.seen_reachable.rms_mm) << " |\n"
       << "| RMS machined - true, everywhere seen (mm) | " << Num(a.seen.rms_mm) << " | "
       << Num(b.seen.rms_mm) << " |\n"
       << "| volume left by roughing (mm^3) | " << Num(a.roughing_left_mm3, 0) << " | "
       << Num(b.roughing_left_mm3, 0) << " |\n"
       << "| rapid moves through material (cells) | " << a.rapid_cuts << " | " << b.rapid_cuts
       << " |\n\n"
       << "Scan-based against truth-based finishing: over the " << s.cl.points
       << " drop points whose footprint the scan observed, the cutter locations lie at most "
       << Num(s.cl.max_mm) << " mm (RMS " << Num(s.cl.rms_mm)
       << " mm) from the truth-based ones (3D distance; the vertical difference at the same XY is "
          "at most "
       << Num(s.cl.vertical_max_mm) << " mm); the scan's largest point error is "
       << (s.point_error_max_mm ? Num(*s.point_error_max_mm) : std::string("unknown"))
       << " mm. The machined surfaces differ by RMS " << Num(s.scan_vs_truth_machined.rms_mm)
       << " mm where the scan saw the part.\n";
  }
  const auto targets = Targets(s);
  if (!targets.empty()) {
    md << "\n## Targets\n\n| target | value | limit | met |\n| --- | --- | --- | --- |\n";
    for (const Target& t : targets)
      md << "| " << t.name << " | " << Num(t.value) << " | " << Num(t.limit) << " | "
         << (t.met ? "yes" : "**no**") << " |\n";
  }
  md << "\nPictures: `depth_map.png`, `toolpath.png`, `machined_minus_true.png`.\n";
  return md.str();
}

// Machines the exact geometry the same way, and fills the comparison figures.
void CompareWithTruth(const MachineOptions& o,
                      const ScanFolder& scan,
                      const DepthMap& map,
                      const Plans& plans,
                      const Machined& machined,
                      MachineSummary* s,
                      HeightGrid* residual) {
  const MachiningParams& p = s->params;
  const RayCaster caster(scan.config.workpiece);
  const double floor_z = scan.config.workpiece.Bounds().min().z();
  Progress(o, "the exact geometry: depth map, toolpaths and simulation");
  const TrueDepth true_depth = CastTrueDepth(caster, map.height, 3, floor_z);
  s->depth = CompareDepth(map, caster, floor_z);
  const ToolSurface truth_surface =
      MakeToolSurface(TruthMap(true_depth), p.depth_map.guard_cells, "truth");
  const std::vector<uint8_t> observed = ObservedFootprints(map, p.depth_map.guard_cells, 0);
  for (size_t k = 0; k < truth_surface.z.Size(); ++k)
    if (observed[k])
      s->tool_surface_error_max_mm = std::max<double>(
          s->tool_surface_error_max_mm, std::abs(s->surface.z.z[k] - truth_surface.z.z[k]));
  const Plans truth_plans =
      PlanBoth(truth_surface, p, RegionOf(scan.config), s->stock_top_mm, s->safe_z_mm, o.threads);
  Progress(o, "the exact geometry: simulation");
  const Machined truth_machined = Simulate(
      truth_plans, {}, {}, SimulationGrid(RegionOf(scan.config), p, s->stock_top_mm), o.threads);
  Progress(o, "the exact geometry: the true part on the simulation grid");
  const HeightGrid truth = CastTrueDepth(caster, machined.finished, 1, floor_z).max;
  // Seen: what the scan covered, the gaps between its lines included (not only the cells a point
  // fell in, which alternate with the raster's lines and would sample its cusps unevenly).
  const std::vector<uint8_t> seen = SeenMask(truth, map.height, observed);
  // Finishable: where the same program computed from the exact geometry leaves at most the
  // analytic scallop and 0.01 mm more (what the tool can reach at all).
  const std::vector<uint8_t> reachable =
      Within(truth_machined.finished, truth, s->scallop_analytic_mm + 0.01);
  const double r = p.finishing.tool.Radius();
  // Flat: nothing but the flat within reach of the tools that finish the cell (2 R), the guard and
  // a map cell, and a step-over: there the analytic scallop applies.
  const double reach =
      2 * r + (p.depth_map.guard_cells + 1) * p.depth_map.cell + p.finishing.step_over;
  const std::vector<uint8_t> flat = FlatAreas(truth, reach, 1e-4);
  s->scan_based = Figures(machined, truth, seen, reachable, flat, p);
  s->truth_based = Figures(truth_machined, truth, seen, reachable, flat, p);
  CompareFinishing(plans.finish, truth_plans.finish, map, p, s);
  s->scan_vs_truth_machined = Residual(machined.finished, truth_machined.finished, seen);
  *residual = machined.finished;
  for (size_t k = 0; k < residual->Size(); ++k) residual->z[k] -= truth.z[k];
}

}  // namespace

std::string MachineSummary::BriefReport() const {
  std::ostringstream o;
  o << std::fixed << std::setprecision(4);
  for (const auto& g : programs)
    o << g.name << ": " << g.moves << " moves, "
      << (g.checked ? (g.interpreted_equal ? "rs274: exit 0, moves as intended"
                                           : "rs274: DIFFERENT (" + g.difference + ")")
                    : "rs274 not found: not checked")
      << "\n";
  if (scan_based) {
    o << "gouge max " << scan_based->gouge.max_mm << " mm, scallop max "
      << scan_based->scallop.max_mm << " mm (analytic " << scallop_analytic_mm << "), machined RMS "
      << scan_based->seen_reachable.rms_mm << " mm where seen and finishable\n"
      << "scan- vs truth-based cutter locations: at most " << cl.max_mm << " mm apart\n";
  }
  for (const auto& u : unmachined) o << "unmachined: " << u << "\n";
  return o.str();
}

MachineSummary RunMachineJob(const MachineOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  MachineSummary s;
  s.params = ResolveMachiningParams(o);
  const MachiningParams& p = s.params;
  const ScanFolder scan = ReadScanFolder(o.scan_dir);
  s.point_error_max_mm = scan.point_error_max_mm;
  fs::create_directories(o.out_dir);
  Progress(o, "depth map");
  const DepthMap map =
      BuildDepthMap(scan.points, RegionOf(scan.config), p.depth_map.cell, scan.cloud.string());
  WriteDepthMap(map, o.out_dir / "depth");
  s.surface = MakeToolSurface(map, p.depth_map.guard_cells, scan.cloud.string());
  const auto top = std::max_element(s.surface.z.z.begin(), s.surface.z.z.end());
  s.stock_top_mm = RoundNgc(*top + p.stock_top_margin, true);
  s.safe_z_mm = RoundNgc(s.stock_top_mm + p.safe_height, true);
  s.scallop_analytic_mm = ScallopHeight(p.finishing.tool.Radius(), p.finishing.step_over);
  s.scallop_mean_analytic_mm = ScallopMean(p.finishing.tool.Radius(), p.finishing.step_over);
  Progress(o, "toolpaths");
  const Plans plans =
      PlanBoth(s.surface, p, RegionOf(scan.config), s.stock_top_mm, s.safe_z_mm, o.threads);
  s.levels = plans.rough.levels;
  for (const Pocket& k : plans.rough.unreachable)
    s.unmachined.push_back(k.Describe(p.roughing.tool));
  for (const Pocket& k : plans.finish_unreachable)
    s.unmachined.push_back(k.Describe(p.finishing.tool));
  Progress(o, "programs and rs274");
  const std::optional<fs::path> rs274 = o.rs274 ? FindRs274() : std::nullopt;
  const std::string title = Str("povscan machine ", o.scan_dir.string());
  std::vector<Move> rough_moves, finish_moves;
  if (p.roughing.enabled)
    s.programs.push_back(WriteAndCheck(plans.rough.path, title, o.out_dir, rs274, &rough_moves));
  if (p.finishing.enabled)
    s.programs.push_back(WriteAndCheck(plans.finish.path, title, o.out_dir, rs274, &finish_moves));
  Progress(o, "stock simulation");
  const HeightGrid stock = SimulationGrid(RegionOf(scan.config), p, s.stock_top_mm);
  s.sim_cell_mm = stock.cell;
  const Machined machined = Simulate(plans, rough_moves, finish_moves, stock, o.threads);
  HeightGrid residual;
  if (o.truth) CompareWithTruth(o, scan, map, plans, machined, &s, &residual);
  Progress(o, "pictures and report");
  WritePictures(map, plans, o.truth ? &residual : nullptr, o.out_dir);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  WriteText(o.out_dir / "report.json", ReportJson(o, scan, s, map).dump(2) + "\n");
  WriteText(o.out_dir / "report.md", ReportMarkdown(o, s));
  return s;
}

DepthComparison RunDepthMapJob(const fs::path& scan_dir, const fs::path& out_dir, double cell) {
  const ScanFolder scan = ReadScanFolder(scan_dir);
  const DepthMap map = BuildDepthMap(scan.points, RegionOf(scan.config), cell, scan.cloud.string());
  WriteDepthMap(map, out_dir);
  const RayCaster caster(scan.config.workpiece);
  const DepthComparison d = CompareDepth(map, caster, scan.config.workpiece.Bounds().min().z());
  WritePictures(map, Plans{}, nullptr, out_dir);
  fs::remove(out_dir / "toolpath.png");
  const OJson j = {{"scan", scan_dir.string()},
                   {"cell_mm", cell},
                   {"columns", map.height.nx},
                   {"rows", map.height.ny},
                   {"hole_area_mm2", d.hole_area_mm2},
                   {"vs_truth",
                    {{"rms_mm", d.rms_mm},
                     {"max_abs_mm", d.max_abs_mm},
                     {"mean_mm", d.mean_mm},
                     {"cells_compared", d.cells_compared},
                     {"step_cells", d.step_cells},
                     {"step_max_abs_mm", d.step_max_abs_mm},
                     {"step_mm", d.step_mm},
                     {"step_margin_mm", d.margin_mm}}}};
  WriteText(out_dir / "depth_report.json", j.dump(2) + "\n");
  return d;
}

}  // namespace povscan::pipeline
