// machine, depthmap: from a scan folder to a depth map, programs and their check
// (pipeline/machine_job.h).

#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "apps/commands.h"
#include "core/error.h"
#include "pipeline/machine_job.h"

namespace povscan::apps {

namespace {

struct MachineArgs {
  std::string scan, out, tool, roughing_tool, params;
  double step_over{0}, step_down{0}, cell{0.25}, allowance{0};
  bool no_truth{false}, no_rs274{false}, allow_unmachined{false}, quiet{false};
  CLI::App* sub{nullptr};
};

pipeline::MachineOptions ToOptions(const MachineArgs& a) {
  pipeline::MachineOptions o;
  o.scan_dir = a.scan;
  o.out_dir = a.out;
  if (!a.params.empty()) o.params_file = a.params;
  if (!a.tool.empty()) o.tool = machining::ParseToolSpec(a.tool, "--tool");
  if (!a.roughing_tool.empty())
    o.roughing_tool = machining::ParseToolSpec(a.roughing_tool, "--roughing-tool");
  if (a.sub->count("--step-over")) o.step_over = a.step_over;
  if (a.sub->count("--step-down")) o.step_down = a.step_down;
  if (a.sub->count("--cell")) o.cell = a.cell;
  if (a.sub->count("--stock-allowance")) o.stock_allowance = a.allowance;
  o.truth = !a.no_truth;
  o.rs274 = !a.no_rs274;
  o.progress = !a.quiet;
  return o;
}

int RunMachine(const MachineArgs& a) {
  const pipeline::MachineSummary m = pipeline::RunMachineJob(ToOptions(a));
  std::cout << m.BriefReport() << "wrote " << a.out << "/{roughing,finishing}.ngc, " << a.out
            << "/report.{json,md} and pictures\n";
  for (const auto& g : m.programs)
    if (g.checked && !g.interpreted_equal)
      // povscan wrote a program LinuxCNC reads otherwise: a defect of povscan (exit 3).
      throw std::runtime_error(g.file.string() +
                               ": rs274 does not interpret it as intended: " + g.difference);
  if (!m.unmachined.empty() && !a.allow_unmachined)
    throw Error("--tool",
                m.unmachined.front() +
                    (m.unmachined.size() > 1 ? Str(" (and ", m.unmachined.size() - 1, " more)")
                                             : std::string()) +
                    "; --allow-unmachined accepts this");
  return 0;
}

int RunDepthMap(const MachineArgs& a) {
  if (!(a.cell > 0)) throw Error("--cell", Str("must be > 0, got ", a.cell));
  const auto d = pipeline::RunDepthMapJob(a.scan, a.out, a.cell);
  std::cout << std::fixed << std::setprecision(4) << "depth map against the truth: RMS " << d.rms_mm
            << " mm, max " << d.max_abs_mm << " mm over " << d.cells_compared
            << " cells; no point in " << d.hole_area_mm2 << " mm^2\nwrote " << a.out
            << "/depth.{tif,png,yaml}, depth_map.png, depth_report.json\n";
  return 0;
}

}  // namespace

void AddMachineCommands(Commands& commands) {
  auto m = std::make_shared<MachineArgs>();
  CLI::App* machine = commands.Add(
      "machine",
      "Depth map, roughing and finishing programs (RS274/NGC, checked by rs274) from a scan folder",
      [m] { return RunMachine(*m); });
  m->sub = machine;
  machine->add_option("DIR", m->scan, "A folder written by povscan scan")->required();
  machine->add_option("-o,--out", m->out, "Output folder")->required();
  machine->add_option("--tool", m->tool, "Finishing tool TYPE:DIAMETER, e.g. ball:6 (mm)");
  machine->add_option("--roughing-tool", m->roughing_tool, "Roughing tool, e.g. flat:6");
  machine->add_option("--step-over", m->step_over, "Finishing step-over, mm (default 0.5)");
  machine->add_option("--step-down", m->step_down, "Roughing step-down, mm (default 2)");
  machine->add_option("--cell", m->cell, "Depth-map cell, mm (default 0.25)");
  machine->add_option("--stock-allowance", m->allowance, "Left by roughing, mm (default 0.3)");
  machine->add_option("--params", m->params, "Machining parameters (YAML, CAM names)");
  machine->add_flag("--no-truth", m->no_truth, "Skip machining the exact geometry for comparison");
  machine->add_flag("--no-rs274", m->no_rs274, "Do not check the programs with LinuxCNC's rs274");
  machine->add_flag("--allow-unmachined",
                    m->allow_unmachined,
                    "Exit 0 even when a pocket is too narrow for a tool (it is left unmachined)");
  machine->add_flag("-q,--quiet", m->quiet, "No progress lines");

  auto d = std::make_shared<MachineArgs>();
  CLI::App* depthmap = commands.Add("depthmap",
                                    "The depth map of a scan folder (16-bit and float images)",
                                    [d] { return RunDepthMap(*d); });
  d->sub = depthmap;
  depthmap->add_option("DIR", d->scan, "A folder written by povscan scan")->required();
  depthmap->add_option("-o,--out", d->out, "Output folder")->required();
  depthmap->add_option("--cell", d->cell, "Cell, mm (default 0.25)");
}

}  // namespace povscan::apps
