#pragma once
// Running the `shoal` tool from the tests.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

namespace shoal::testing {

/// Runs `shoal <args>` through the shell, stdout and stderr to `log`; returns the exit code
/// (-1 if it did not exit, say on a crash).
inline int RunShoal(const std::string& args, const std::filesystem::path& log) {
  const std::string command =
      std::string(SHOAL_CLI) + " " + args + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// What `mpirun -np N shoal <args>` did: its exit code (-1 if it did not exit) and its output.
struct MpirunResult {
  int code{-1};
  std::string output;
};

/// Runs `shoal <args>` under `mpirun --allow-run-as-root --oversubscribe -np ranks` (root needs
/// the first flag, the 2-core machines the second), output to `log`. Returns nothing, with the
/// reason in `*skipped`, when mpirun is not installed or shoal was built without MPI (it then
/// runs as one process and never prints "MPI ranks").
inline std::optional<MpirunResult> RunShoalUnderMpirun(const std::string& args,
                                                       const std::filesystem::path& log, int ranks,
                                                       std::string* skipped) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) {
    *skipped =
        "mpirun not found: the MPI test is skipped (install openmpi-bin and libopenmpi-dev, then "
        "rebuild)";
    return std::nullopt;
  }
  // Under the sanitizer stage the ranks run without LeakSanitizer: Debian's OpenMPI unloads its
  // plugins before exit and leaves their allocations behind, which LSan can then attribute to no
  // library (so tools/lsan.supp cannot name them). Memory errors are still caught, and the same
  // commands run leak-checked in the single-process half of each MPI test.
  const std::string command =
      "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
      "mpirun --allow-run-as-root --oversubscribe -np " +
      std::to_string(ranks) + " " + std::string(SHOAL_CLI) + " " + args + " > '" + log.string() +
      "' 2>&1";
  const int status = std::system(command.c_str());
  MpirunResult result;
  result.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::ostringstream text;
  text << in.rdbuf();
  result.output = text.str();
  if (result.code == 0 && result.output.find("MPI ranks") == std::string::npos) {
    *skipped = "shoal was built without MPI (SHOAL_MPI=OFF): the MPI test is skipped";
    return std::nullopt;
  }
  return result;
}

}  // namespace shoal::testing
