// `shoal export-coq`: a Prop. 4.2 certificate's leaf cover as a Coq proof
// (proofs/checker/coq_export.h).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "checks/cli/commands.h"
#include "core/common/validate.h"
#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "proofs/checker/coq_export.h"

extern char** environ;  // NOLINT(readability-redundant-declaration): posix_spawnp's environment

namespace shoal::cli {

namespace {

constexpr const char* kCoqFile = "prop42_cover.v";

// Runs `coqc -q file` with its output in `log` and returns its exit status, or -1 when coqc cannot
// be started.
int RunCoqc(const std::string& file, const std::string& log) {
  std::vector<std::string> args = {"coqc", "-q", file};
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "coqc", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status)
                           : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

Action AddExportCoqCommand(CLI::App& app) {
  auto file = std::make_shared<std::string>();
  auto dir = std::make_shared<std::string>();
  auto check = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("export-coq",
                                     "Write a passed Prop. 4.2 certificate's leaf cover as a Coq "
                                     "proof (checked by coqc with CoqInterval)");
  cmd->add_option("certificate", *file,
                  "Certificate JSON written by `shoal certify` (Prop. 4.2, passed, with a cover)")
      ->required();
  cmd->add_option("folder", *dir, "Folder for " + std::string(kCoqFile) + " (replaced as a whole)")
      ->required();
  cmd->add_flag("--check", *check, "Then run coqc on it: exit 0 only if Coq accepts every lemma");
  return [file, dir, check] {
    const std::string text = io::ReadFileLimited(*file, "certificate");
    const checker::CoqExport coq = checker::ExportProp42ToCoq(text, *file);
    if (!coq.ok) {
      std::cout << *file << ": cannot be exported, " << coq.failures.size() << " finding(s):\n";
      for (std::size_t i = 0; i < std::min<std::size_t>(coq.failures.size(), 10); ++i) {
        std::cout << "  " << coq.failures[i] << "\n";
      }
      return 1;
    }
    io::OutputFolder folder(*dir, "export-coq", "folder");
    const std::string staged = folder.staging() + "/" + kCoqFile;
    io::WriteFileAtomically(staged, coq.text);
    const std::string written = *dir + "/" + kCoqFile;
    if (!*check) {
      folder.Commit();
      std::cout << "wrote " << written << ": " << coq.leaves << " leaf lemmas, " << coq.cuts
                << " case splits of the cover lemma prop42_decrease, for input bounds that are "
                << coq.standing << "\ncheck it with: coqc " << written << "\n";
      return 0;
    }
    // coqc checks the staged file, so its .vo, .glob and log are written beside it, into the
    // folder.
    const auto start = std::chrono::steady_clock::now();
    const int rc = RunCoqc(staged, folder.staging() + "/coqc.log");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (rc < 0) {
      folder.Commit();  // the Coq file is written; only the check could not run
      std::cout << "wrote " << written << "\n";
      std::cerr << "error: --check: coqc cannot be run (install the Debian packages coq and "
                   "libcoq-interval: make deps)\n";
      return 2;
    }
    const std::string log = io::ReadFileLimited(folder.staging() + "/coqc.log", "coqc.log");
    folder.Commit();
    std::cout << "wrote " << written << ": " << coq.leaves << " leaf lemmas, " << coq.cuts
              << " case splits of the cover lemma prop42_decrease; coqc's output in " << *dir
              << "/coqc.log\n";
    if (rc != 0) {
      const std::string lemma = checker::CoqFailedLemma(coq.text, log);
      // A failed `interval` is a proof not found within its budget, not a disproof.
      std::cout << written << ": NOT PROVED by Coq (coqc exit " << rc << ", " << seconds << " s)"
                << (lemma.empty() ? std::string()
                                  : ": " + lemma +
                                        " could not be proved (its statement may be false, or the "
                                        "tactic's budget too small)")
                << "\n"
                << log;
      return 1;
    }
    std::cout << written << ": Coq accepts every lemma and the cover lemma prop42_decrease ("
              << seconds << " s)"
              << " for the certificate's input bounds, which are " << coq.standing << "\n"
              << log;
    return 0;
  };
}

}  // namespace shoal::cli
