// Machining parameters from YAML: defaults, CAM names, tool specs and refusals.

#include "machining/cam_params.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.h"

namespace povscan::machining {
namespace {

std::string Message(const std::string& yaml) {
  try {
    LoadMachiningParams(LoadYamlString(yaml, "m.yaml"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(CamParamsTest, ReadsCamNamesOverDefaults) {
  const MachiningParams p = LoadMachiningParams(LoadYamlString(
      "stock_allowance: 0.2\nsafe_height: 8\n"
      "finishing: { tool_type: flat, tool_diameter: 10, step_over: 1.5, feed_rate: 900 }\n"
      "roughing: { step_down: 3, spindle_speed: 9000 }\ndepth_map: { cell: 0.5 }\n"));
  EXPECT_DOUBLE_EQ(p.stock_allowance, 0.2);
  EXPECT_DOUBLE_EQ(p.safe_height, 8);
  EXPECT_EQ(p.finishing.tool.type, ToolType::kFlat);
  EXPECT_DOUBLE_EQ(p.finishing.tool.diameter, 10);
  EXPECT_DOUBLE_EQ(p.finishing.step_over, 1.5);
  EXPECT_DOUBLE_EQ(p.finishing.feed_rate, 900);
  EXPECT_DOUBLE_EQ(p.roughing.step_down, 3);
  EXPECT_DOUBLE_EQ(p.roughing.spindle_speed, 9000);
  EXPECT_EQ(p.roughing.tool.type, ToolType::kFlat);  // default
  EXPECT_DOUBLE_EQ(p.depth_map.cell, 0.5);
  EXPECT_EQ(p.depth_map.guard_cells, 1);
}

TEST(CamParamsTest, RefusesBadValuesWithTheirPlace) {
  EXPECT_NE(Message("finishing: { step_over: -0.5 }\n").find("m.yaml:1 key 'finishing.step_over'"),
            std::string::npos);
  EXPECT_NE(Message("finishing: { tool_type: bull }\n").find("is not one of: ball | flat"),
            std::string::npos);
  EXPECT_NE(Message("finishing: { stepover: 1 }\n").find("unknown key 'stepover'"),
            std::string::npos);
  EXPECT_NE(Message("roughing: { step_over: 4 }\n").find("more than the radius of the 6 mm flat"),
            std::string::npos);
}

TEST(CamParamsTest, TheExampleFileStatesTheDefaults) {
  const MachiningParams f = LoadMachiningParams(
      LoadYamlFile(std::filesystem::path(POVSCAN_SOURCE_DIR) / "examples/machining.yaml"));
  const MachiningParams d;
  EXPECT_EQ(f.stock_allowance, d.stock_allowance);
  EXPECT_EQ(f.safe_height, d.safe_height);
  EXPECT_EQ(f.max_path_points, d.max_path_points);
  EXPECT_EQ(f.depth_map.cell, d.depth_map.cell);
  EXPECT_EQ(f.roughing.tool.type, d.roughing.tool.type);
  EXPECT_EQ(f.roughing.tool.diameter, d.roughing.tool.diameter);
  EXPECT_EQ(f.roughing.step_over, d.roughing.step_over);
  EXPECT_EQ(f.roughing.step_down, d.roughing.step_down);
  EXPECT_EQ(f.finishing.tool.type, d.finishing.tool.type);
  EXPECT_EQ(f.finishing.step_over, d.finishing.step_over);
  EXPECT_EQ(f.finishing.spindle_speed, d.finishing.spindle_speed);
  EXPECT_EQ(f.simulation.cell, d.simulation.cell);
  EXPECT_EQ(f.simulation.gouge_tolerance, d.simulation.gouge_tolerance);
}

TEST(CamParamsTest, ToolSpecs) {
  const Tool t = ParseToolSpec("ball:6", "--tool");
  EXPECT_EQ(t.type, ToolType::kBall);
  EXPECT_DOUBLE_EQ(t.diameter, 6);
  EXPECT_EQ(ParseToolSpec("flat:12.5", "--tool").type, ToolType::kFlat);
  EXPECT_THROW(ParseToolSpec("ball", "--tool"), Error);
  EXPECT_THROW(ParseToolSpec("ball:-3", "--tool"), Error);
  EXPECT_THROW(ParseToolSpec("drill:3", "--tool"), Error);
  MachiningParams p;
  p.finishing.step_over = -0.5;
  try {
    CheckMachiningParams(p, "--step-over");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--step-over: finishing.step_over must be > 0, got -0.5");
  }
}

}  // namespace
}  // namespace povscan::machining
