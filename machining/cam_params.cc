#include "machining/cam_params.h"

#include "core/error.h"

namespace povscan::machining {

const char* ToolTypeName(ToolType type) { return type == ToolType::kBall ? "ball" : "flat"; }

ToolType ParseToolType(const std::string& text, const std::string& source) {
  if (text == "ball") return ToolType::kBall;
  if (text == "flat") return ToolType::kFlat;
  throw Error(source, Str("unknown tool type '", text, "'; expected ball | flat"));
}

std::string Tool::Describe() const { return Str(diameter, " mm ", ToolTypeName(type)); }

Tool ParseToolSpec(const std::string& spec, const std::string& source) {
  const size_t colon = spec.find(':');
  POVSCAN_THROW_UNLESS(colon != std::string::npos,
                       source,
                       "expected TYPE:DIAMETER such as ball:6 or flat:10, got '",
                       spec,
                       "'");
  Tool tool;
  tool.type = ParseToolType(spec.substr(0, colon), source);
  double d = 0;
  POVSCAN_THROW_UNLESS(ParseNumber(spec.substr(colon + 1), &d) && d > 0 && std::isfinite(d),
                       source,
                       "the tool diameter must be a number > 0 (mm), got '",
                       spec.substr(colon + 1),
                       "'");
  tool.diameter = d;
  return tool;
}

namespace {

void ReadTool(YamlMap& m, Tool* tool) {
  std::string type = ToolTypeName(tool->type);
  m.GetChoice("tool_type", &type, {"ball", "flat"});
  tool->type = ParseToolType(type, m.node().Source());
  m.Get("tool_diameter", &tool->diameter, Positive());
  m.Get("tool_number", &tool->number, Between(1, 99999));
}

void ReadRoughing(const YamlNode& node, RoughingParams* p) {
  YamlMap m(node);
  m.Get("enabled", &p->enabled);
  ReadTool(m, &p->tool);
  m.Get("step_down", &p->step_down, Positive());
  m.Get("step_over", &p->step_over, NonNegative());
  m.Get("feed_rate", &p->feed_rate, Positive());
  m.Get("plunge_rate", &p->plunge_rate, Positive());
  m.Get("spindle_speed", &p->spindle_speed, Positive());
  m.Finish();
}

void ReadFinishing(const YamlNode& node, FinishingParams* p) {
  YamlMap m(node);
  m.Get("enabled", &p->enabled);
  ReadTool(m, &p->tool);
  m.Get("step_over", &p->step_over, Positive());
  m.Get("sample_step", &p->sample_step, NonNegative());
  m.Get("feed_rate", &p->feed_rate, Positive());
  m.Get("plunge_rate", &p->plunge_rate, Positive());
  m.Get("spindle_speed", &p->spindle_speed, Positive());
  m.Finish();
}

}  // namespace

MachiningParams LoadMachiningParams(const YamlNode& node) {
  MachiningParams p;
  YamlMap m(node);
  m.Get("stock_allowance", &p.stock_allowance, NonNegative());
  m.Get("stock_top_margin", &p.stock_top_margin, NonNegative());
  m.Get("safe_height", &p.safe_height, Positive());
  double max_points = static_cast<double>(p.max_path_points);
  m.Get("max_path_points", &max_points, Between(1, 1e9));
  p.max_path_points = static_cast<int64_t>(max_points);
  if (auto d = m.Maybe("depth_map")) {
    YamlMap dm(*d);
    dm.Get("cell", &p.depth_map.cell, Positive());
    dm.Get("guard_cells", &p.depth_map.guard_cells, Between(0, 10));
    dm.Finish();
  }
  if (auto r = m.Maybe("roughing")) ReadRoughing(*r, &p.roughing);
  if (auto f = m.Maybe("finishing")) ReadFinishing(*f, &p.finishing);
  if (auto s = m.Maybe("simulation")) {
    YamlMap sm(*s);
    sm.Get("cell", &p.simulation.cell, Positive());
    sm.Get("gouge_tolerance", &p.simulation.gouge_tolerance, NonNegative());
    sm.Finish();
  }
  m.Finish();
  CheckMachiningParams(p, node.Source());
  return p;
}

void CheckMachiningParams(const MachiningParams& p, const std::string& source) {
  auto positive = [&](double v, const char* name) {
    POVSCAN_THROW_UNLESS(v > 0 && std::isfinite(v), source, name, " must be > 0, got ", v);
  };
  positive(p.roughing.tool.diameter, "roughing.tool_diameter");
  positive(p.finishing.tool.diameter, "finishing.tool_diameter");
  positive(p.roughing.step_down, "roughing.step_down");
  POVSCAN_THROW_UNLESS(p.roughing.step_over >= 0,
                       source,
                       "roughing.step_over must be >= 0 (0: 40 % of the tool), got ",
                       p.roughing.step_over);
  positive(p.finishing.step_over, "finishing.step_over");
  positive(p.depth_map.cell, "depth_map.cell");
  positive(p.simulation.cell, "simulation.cell");
  positive(p.safe_height, "safe_height");
  POVSCAN_THROW_UNLESS(
      p.stock_allowance >= 0, source, "stock_allowance must be >= 0, got ", p.stock_allowance);
  POVSCAN_THROW_UNLESS(p.finishing.sample_step >= 0,
                       source,
                       "finishing.sample_step must be >= 0, got ",
                       p.finishing.sample_step);
  POVSCAN_THROW_UNLESS(p.roughing.UsedStepOver() <= p.roughing.tool.Radius() + 1e-9,
                       source,
                       "roughing.step_over ",
                       p.roughing.UsedStepOver(),
                       " mm is more than the radius of the ",
                       p.roughing.tool.Describe(),
                       ": its rings would leave islands uncut");
  POVSCAN_THROW_UNLESS(p.finishing.step_over < p.finishing.tool.diameter,
                       source,
                       "finishing.step_over ",
                       p.finishing.step_over,
                       " mm is not narrower than the ",
                       p.finishing.tool.Describe());
}

}  // namespace povscan::machining
