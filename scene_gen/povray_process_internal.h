#pragma once
// Internal to scene_gen/povray_runner.cc: starting povray processes that die with povscan.

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace povscan::scene_gen::internal {

/// The absolute path of `program` (as given if it holds a '/', else searched on PATH); empty if
/// there is no such executable.
std::string ResolveProgram(const std::string& program);

/// Starts `argv` (argv[0] an absolute path) in a process group of its own, stdin from /dev/null,
/// stdout and stderr into `log`, killed by the kernel (SIGKILL) if the calling thread dies. Throws
/// Error if the program cannot be executed.
pid_t SpawnInOwnGroup(const std::vector<std::string>& argv, const std::filesystem::path& log);

/// Kills process group `pid` with SIGKILL and reaps `pid`.
void KillAndReap(pid_t pid);

}  // namespace povscan::scene_gen::internal
