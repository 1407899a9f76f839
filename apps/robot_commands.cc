// robot fk, robot ik, probe-info.

#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "core/probe.h"
#include "robot/kinematics.h"

namespace povscan::apps {

namespace {

struct RobotArgs {
  std::string model{"viper_s650"};
  std::vector<double> joints, location;
  std::string probe_file;
};

int RunFk(const RobotArgs& a) {
  const auto arm = robot::ArmByName(a.model, "--model");
  robot::Joints q;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(a.joints[i])) throw Error("--joints", Str("J", i + 1, " is not finite"));
    q[i] = a.joints[i];
  }
  std::cout << FormatVPlus(ToVPlus(robot::ForwardKinematics(arm, q)), 4) << "\n";
  return 0;
}

int RunIk(const RobotArgs& a) {
  const auto arm = robot::ArmByName(a.model, "--model");
  for (double v : a.location)
    if (!std::isfinite(v)) throw Error("--location", "values must be finite");
  const auto& l = a.location;
  const auto sols =
      robot::InverseKinematics(arm, ToTransform({l[0], l[1], l[2], l[3], l[4], l[5]}));
  if (sols.empty()) throw Error("--location", "out of reach of " + a.model);
  std::cout << std::fixed << std::setprecision(4);
  for (const auto& sl : sols) {
    for (double v : sl.q) std::cout << std::setw(10) << v << ' ';
    std::cout << ' ' << sl.branch.Name()
              << (sl.within_limits ? "  within limits" : "  OUTSIDE limits")
              << (sl.singular.shoulder ? "  shoulder-singular" : "")
              << (sl.singular.elbow ? "  elbow-singular" : "")
              << (sl.singular.wrist ? "  wrist-singular" : "") << "\n";
  }
  return 0;
}

int RunProbeInfo(const RobotArgs& a) {
  const Probe probe = LoadProbe(LoadYamlFile(a.probe_file));
  std::cout << std::fixed << std::setprecision(3);
  for (size_t k = 0; k < probe.cameras.size(); ++k) {
    const auto& c = probe.cameras[k];
    const FieldOfView f = ComputeFieldOfView(probe, static_cast<int>(k));
    std::cout << c.name << ": " << c.width << "x" << c.height << " px, f = " << c.fx
              << " px, X_PC (V+) = " << FormatVPlus(ToVPlus(c.X_PC), 3) << "\n"
              << "  range " << f.near_mm << " - " << f.far_mm << " mm, line width "
              << f.width_near_mm << " mm at near, " << f.width_far_mm << " mm at far\n"
              << "  apex O' at z = " << f.apex_P.z() << " mm (laser origin O at 0)\n"
              << "  depth resolution " << f.mm_per_px_near << " mm/px at near, " << f.mm_per_px_far
              << " mm/px at far\n";
  }
  std::cout << "frame rate " << probe.timing.MaxFrameRate(probe.cameras[0].height)
            << " fps for the full sensor, up to " << probe.timing.max_fps << " fps\n";
  return 0;
}

}  // namespace

void AddRobotCommands(Commands& commands) {
  auto a = std::make_shared<RobotArgs>();
  CLI::App* robot = commands.app().add_subcommand("robot", "Adept Viper kinematics");
  robot->require_subcommand(1);
  CLI::App* fk = commands.Add(
      "fk",
      "Print the flange's V+ location for joint angles (degrees)",
      [a] { return RunFk(*a); },
      robot);
  fk->add_option("--model", a->model, "viper_s650 | viper_s850");
  fk->add_option("--joints", a->joints, "J1 J2 J3 J4 J5 J6 in degrees")->required()->expected(6);
  CLI::App* ik = commands.Add(
      "ik",
      "Print every joint solution for a flange V+ location",
      [a] { return RunIk(*a); },
      robot);
  ik->add_option("--model", a->model, "viper_s650 | viper_s850");
  ik->add_option("--location", a->location, "X Y Z YAW PITCH ROLL (mm, degrees, Z-Y-Z)")
      ->required()
      ->expected(6);
  CLI::App* info = commands.Add("probe-info", "Print a probe's field of view and resolution", [a] {
    return RunProbeInfo(*a);
  });
  info->add_option("PROBE", a->probe_file, "Probe file (YAML)")->required();
}

}  // namespace povscan::apps
