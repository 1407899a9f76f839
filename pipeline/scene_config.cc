#include "pipeline/scene_config.h"

#include "core/error.h"

namespace povscan::pipeline {

namespace {

SceneConfig LoadScene(const YamlNode& root, const WorkLimits& limits) {
  SceneConfig c;
  c.file = root.file();
  YamlMap m(root);
  c.inputs.push_back(c.file);
  c.workpiece = LoadWorkpiece(m.Need("workpiece"));
  std::error_code ec;
  for (const Solid& s : c.workpiece.parts)
    if (const auto* mesh = std::get_if<MeshSolid>(&s);
        mesh && std::filesystem::exists(mesh->source, ec))
      c.inputs.push_back(std::filesystem::absolute(mesh->source).lexically_normal());
  const YamlNode probe = m.Need("probe");
  if (probe.IsScalar()) {
    const auto path = probe.AsPath();
    c.inputs.push_back(std::filesystem::absolute(path).lexically_normal());
    try {
      c.probe = LoadProbe(LoadYamlFile(path));
    } catch (const Error& e) {
      throw Error(probe.Source(), e.what());
    }
  } else {
    c.probe = LoadProbe(probe);
  }
  c.scan = robot::LoadScanParams(m.Need("scan"));
  if (auto r = m.Maybe("robot")) c.robot = robot::LoadRobotPlacement(*r);
  if (auto t = m.Maybe("table")) {
    c.table = robot::LoadRotaryTable(*t);
    c.workpiece.parts.push_back(c.table->Disc());
  }
  if (auto a = m.Maybe("adaptive")) c.adaptive = planner::LoadAdaptiveParams(*a);
  if (auto v = m.Maybe("coverage")) c.coverage = planner::LoadCoverageParams(*v);
  if (auto o = m.Maybe("overview")) c.overview = scene_gen::LoadOverviewParams(*o);
  if (auto r = m.Maybe("render")) c.render = scene_gen::LoadRenderParams(*r);
  if (auto e = m.Maybe("extractor")) c.extractor = image_proc::LoadExtractorParams(*e);
  if (auto r = m.Maybe("robust")) c.robust = cloud::LoadRobustParams(*r);
  if (auto s = m.Maybe("sensor")) c.sensor = image_proc::LoadSensorParams(*s);
  if (auto s = m.Maybe("sync")) {
    YamlMap sm(*s);
    if (auto n = sm.Maybe("controller")) c.controller = sync::LoadControllerParams(*n);
    if (auto n = sm.Maybe("interpolation")) c.interpolation = sync::LoadInterpolationParams(*n);
    sm.Finish();
  }
  m.Finish();
  const auto standoff = root.Child("scan").Child("standoff");
  POVSCAN_THROW_UNLESS(
      c.scan.standoff_mm >= c.probe.near_mm && c.scan.standoff_mm <= c.probe.far_mm,
      standoff.Source(),
      "standoff ",
      c.scan.standoff_mm,
      " mm is outside the probe's measuring range [",
      c.probe.near_mm,
      ", ",
      c.probe.far_mm,
      "] mm");
  POVSCAN_THROW_UNLESS(c.table || (c.scan.table_angles.size() == 1 && c.scan.table_angles[0] == 0),
                       root.Child("scan").Child("table_angles").Source(),
                       "table angles are set but the scene has no `table:`");
  c.scan.budget.limits = limits;
  c.scan.budget.sources = KeySources(root);  // every key of the file, for size refusals
  return c;
}

}  // namespace

SceneConfig LoadSceneConfig(const std::filesystem::path& file, const WorkLimits& limits) {
  return LoadScene(LoadYamlFile(std::filesystem::absolute(file).lexically_normal()), limits);
}

SceneConfig LoadSceneConfigText(const std::string& text,
                                const std::filesystem::path& name,
                                const WorkLimits& limits) {
  return LoadScene(
      LoadYamlString(text, std::filesystem::absolute(name).lexically_normal().string()), limits);
}

}  // namespace povscan::pipeline
