// povscan: the command-line program. Thin: each subcommand (apps/*_commands.cc) parses its flags
// and calls one pipeline/ entry point; main() is the one place (with tests) that catches
// povscan::Error.

#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "core/error.h"

int main(int argc, char** argv) {
  using namespace povscan;
  CLI::App app{"povscan: a robot-mounted laser-triangulation scanner simulated with POV-Ray"};
  app.require_subcommand(1);
  apps::Commands commands(app);
  apps::AddScanCommands(commands);
  apps::AddStudyCommands(commands);
  apps::AddSyncCommands(commands);
  apps::AddRobotCommands(commands);
  apps::AddMachineCommands(commands);
  apps::AddLiveCommands(commands);
  apps::AddClusterCommands(commands);
  apps::AddCalibCommands(commands);
  apps::AddDatasetCommands(commands);
  apps::AddPartsCommands(commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version: CLI11 prints them. A usage error is bad input: one line, exit code 2
    // (app.exit would add a second line, "Run with --help for more information.").
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "povscan: error: " << e.what() << " (povscan --help)\n";
    return 2;
  }
  try {
    return commands.RunParsed();
  } catch (const Interrupted& e) {  // SIGINT/SIGTERM: 130/143; what was finished is kept
    std::cerr << "povscan: " << e.what() << "\n";
    return e.ExitStatus();
  } catch (const Error& e) {
    std::cerr << "povscan: error: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A path given by a flag or a file that the file system refuses (too long, not creatable,
    // not permitted, empty): bad input, named with the file system's reason.
    const std::string path = e.path1().empty() ? "an empty path" : e.path1().string();
    std::cerr << "povscan: error: " << path << ": " << e.code().message() << " (" << e.what()
              << ")\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "povscan: internal error: " << e.what() << "\n";
    return 3;
  }
}
