#pragma once
// Running the `shoal` tool from the tests.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace shoal::testing {

/// Runs `shoal <args>` through the shell, stdout and stderr to `log`; returns the exit code
/// (-1 if it did not exit, say on a crash).
inline int RunShoal(const std::string& args, const std::filesystem::path& log) {
  const std::string command = std::string(SHOAL_CLI) + " " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace shoal::testing
