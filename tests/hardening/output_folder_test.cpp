// Whole-run atomicity (issue 21): a command's output folder is staged beside its target and
// replaced in one rename, one run at a time (a lock), with nothing left by a killed run after
// the next one (core/io/output_folder.h).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <thread>

#include <catch2/catch.hpp>

#include "core/io/atomic_file.h"
#include "core/io/output_folder.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunShoal;
using testing::TempDir;

std::set<std::string> Names(const fs::path& dir) {
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Names beside `target` that belong to a run in progress or a killed one.
int Leftovers(const fs::path& parent) {
  int count = 0;
  for (const std::string& n : Names(parent)) {
    if (n.find(".staging-") != std::string::npos || n.find(".old-") != std::string::npos) ++count;
  }
  return count;
}

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST_CASE("OutputFolder: a new folder appears whole, with its list of files", "[hardening][io]") {
  TempDir dir("shoal_of_new");
  const std::string target = dir / "run";
  {
    io::OutputFolder folder(target);
    REQUIRE(fs::is_directory(folder.staging()));
    REQUIRE(folder.staging() != target);
    REQUIRE(fs::path(folder.staging()).parent_path() == dir.path());
    io::WriteFileAtomically(folder.staging() + "/a.csv", "a");
    io::WriteFileAtomically(folder.staging() + "/b.svg", "b");
    REQUIRE(folder.Final(folder.staging() + "/a.csv") == target + "/a.csv");
    REQUIRE(folder.Final("elsewhere/a.csv") == "elsewhere/a.csv");
    REQUIRE(!fs::exists(target));  // nothing is visible before the commit
    folder.Commit();
    REQUIRE(!fs::exists(folder.staging()));
  }
  REQUIRE(Names(target) == std::set<std::string>{".shoal-files", "a.csv", "b.svg"});
  REQUIRE(ReadText(target + "/.shoal-files") == "a.csv\nb.svg\n");
  REQUIRE(Leftovers(dir.path()) == 0);
}

TEST_CASE("OutputFolder: a replaced folder drops the old run's files and keeps everyone else's", "[hardening][io]") {
  TempDir dir("shoal_of_replace");
  const std::string target = dir / "run";
  {
    io::OutputFolder folder(target);
    Write(folder.staging() + "/timeseries.csv", "old");
    Write(folder.staging() + "/monitors.svg", "old figure");
    folder.Commit();
  }
  // The user's own file and another command's folder nested in this one (out/S1/tune).
  Write(target + "/notes.txt", "mine");
  fs::create_directories(target + "/tune");
  Write(target + "/tune/tune.json", "{}");
  // A temporary an earlier version left behind.
  Write(target + "/.timeseries.csv.tmp-0123456789abcdef", "half");
  {
    io::OutputFolder folder(target);
    Write(folder.staging() + "/timeseries.csv", "new");
    folder.Commit();
  }
  REQUIRE(Names(target) == std::set<std::string>{".shoal-files", "notes.txt", "timeseries.csv", "tune"});
  REQUIRE(ReadText(target + "/timeseries.csv") == "new");
  REQUIRE(ReadText(target + "/notes.txt") == "mine");
  REQUIRE(ReadText(target + "/tune/tune.json") == "{}");
  // Carried over, not listed: the next run keeps them again.
  REQUIRE(ReadText(target + "/.shoal-files") == "timeseries.csv\n");
  REQUIRE(Leftovers(dir.path()) == 0);

  // A folder no shoal run wrote keeps everything the run does not replace.
  const std::string plain = dir / "plain";
  fs::create_directories(plain);
  Write(plain + "/summary.json", "theirs");
  Write(plain + "/data.bin", "theirs");
  {
    io::OutputFolder folder(plain);
    Write(folder.staging() + "/summary.json", "ours");
    folder.Commit();
  }
  REQUIRE(ReadText(plain + "/summary.json") == "ours");
  REQUIRE(ReadText(plain + "/data.bin") == "theirs");
}

TEST_CASE("OutputFolder: a run that does not commit leaves the target as it was", "[hardening][io]") {
  TempDir dir("shoal_of_abort");
  const std::string target = dir / "run";
  fs::create_directories(target);
  Write(target + "/summary.json", "earlier");
  std::string staging;
  try {
    io::OutputFolder folder(target);
    staging = folder.staging();
    Write(staging + "/summary.json", "half of a new run");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {
  }
  REQUIRE(!staging.empty());
  REQUIRE(!fs::exists(staging));
  REQUIRE(Names(target) == std::set<std::string>{"summary.json"});
  REQUIRE(ReadText(target + "/summary.json") == "earlier");
}

TEST_CASE("OutputFolder: one run at a time, and a killed run's leftovers go with the next", "[hardening][io]") {
  TempDir dir("shoal_of_lock");
  const std::string target = dir / "run";
  {
    io::OutputFolder first(target);
    // flock locks belong to the open file, so a second open in the same process conflicts too.
    REQUIRE_THROWS_WITH(io::OutputFolder(target, "--out"),
                        Catch::Contains("--out = " + target + ": another shoal run is writing this folder (process " +
                                        std::to_string(::getpid()) + ")"));
    REQUIRE_THROWS_AS(io::FolderLock(target, "--out"), io::FileError);
    REQUIRE_NOTHROW(io::OutputFolder(dir / "other"));  // another target is another lock
  }
  REQUIRE_NOTHROW(io::FolderLock(target, "--out"));  // released with the first
  // What a SIGKILL leaves: a staging folder (and an old tree) beside the target.
  fs::create_directories(dir.path() / ".run.staging-00000000deadbeef" / "sub");
  Write((dir.path() / ".run.staging-00000000deadbeef" / "sub" / "x").string(), "x");
  fs::create_directories(dir.path() / ".run.old-00000000deadbeef");
  fs::create_directories(dir.path() / ".runner.staging-00000000deadbeef");  // another target's: kept
  {
    io::OutputFolder folder(target);
    REQUIRE(Leftovers(dir.path()) == 2);  // this run's staging and the other target's
    folder.Commit();
  }
  REQUIRE(Names(dir.path()) == std::set<std::string>{".other.lock", ".run.lock", ".runner.staging-00000000deadbeef", "run"});
}

TEST_CASE("OutputFolder: refused targets name the option and the reason", "[hardening][io]") {
  TempDir dir("shoal_of_refused");
  REQUIRE_THROWS_WITH(io::OutputFolder(""), Catch::Contains("--out = '': must name a folder"));
  Write(dir / "file", "x");
  REQUIRE_THROWS_WITH(io::OutputFolder(dir / "file"), Catch::Contains("is not a folder"));
  REQUIRE_THROWS_WITH(io::OutputFolder(dir / "file/below"), Catch::Contains("cannot create the folder"));
  // The working folder or one that contains it would be swapped away under the shell.
  REQUIRE_THROWS_WITH(io::OutputFolder("."), Catch::Contains("is the working folder or contains it"));
  REQUIRE_THROWS_WITH(io::OutputFolder(fs::current_path().parent_path().string()),
                      Catch::Contains("is the working folder or contains it"));
  // A symbolic link to a folder: the folder it points to is replaced, the link stays.
  fs::create_directories(dir.path() / "real");
  fs::create_directory_symlink(dir.path() / "real", dir.path() / "link");
  {
    io::OutputFolder folder(dir / "link");
    Write(folder.staging() + "/a", "a");
    folder.Commit();
  }
  REQUIRE(fs::is_symlink(dir.path() / "link"));
  REQUIRE(ReadText(dir / "real/a") == "a");
}

// Starts `shoal <args>` in the background; returns its process id.
pid_t Spawn(const std::string& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command = "exec " + std::string(SHOAL_CLI) + " " + args + " > '" + log.string() + "' 2>&1";
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Waits (at most a minute) until a staging folder appears in `parent`.
bool WaitForStaging(const fs::path& parent) {
  for (int i = 0; i < 6000; ++i) {
    if (Leftovers(parent) > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST_CASE("OutputFolder: shoal simulate killed or run twice at once leaves a consistent folder", "[hardening][cli]") {
  TempDir dir("shoal_of_cli");
  const fs::path out = dir.path() / "S1";
  REQUIRE(RunShoal("simulate S1 --no-monitors --out '" + out.string() + "'", dir / "log") == 0);
  const std::string before = ReadText(out / "timeseries.csv");
  const std::set<std::string> files = Names(out);
  REQUIRE(files.count("timeseries.csv") == 1);
  // A slow run to interrupt (dt = 20 us: 18 million steps, about 7 s here).
  const std::string slow = "simulate S1 --set dt=0.00002 --set output_rate=10 --out '" + out.string() + "'";

  SECTION("SIGTERM: the staging folder is removed and the earlier run's files are untouched") {
    const pid_t pid = Spawn(slow, dir.path() / "slow.log");
    REQUIRE(WaitForStaging(dir.path()));
    // A long run says where it is (issue 21: progress on long simulations), after its first second.
    bool progress = false;
    for (int i = 0; i < 6000 && !progress; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::ifstream in(dir.path() / "slow.log");
      const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      progress = text.find("simulate: t = ") != std::string::npos && text.find(" s left") != std::string::npos;
    }
    REQUIRE(progress);
    // A second run into the same folder meanwhile: refused, exit 2, nothing written.
    REQUIRE(RunShoal("simulate S1 --out '" + out.string() + "'", dir / "second.log") == 2);
    REQUIRE_THAT(ReadText(dir / "second.log"), Catch::Contains("another shoal run is writing this folder"));
    REQUIRE(::kill(pid, SIGTERM) == 0);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(WTERMSIG(status) == SIGTERM);
    REQUIRE(Leftovers(dir.path()) == 0);
  }
  SECTION("SIGKILL: the staging folder stays until the next run into the folder, which removes it") {
    const pid_t pid = Spawn(slow, dir.path() / "slow.log");
    REQUIRE(WaitForStaging(dir.path()));
    REQUIRE(::kill(pid, SIGKILL) == 0);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(Leftovers(dir.path()) == 1);
    REQUIRE(ReadText(out / "timeseries.csv") == before);
    REQUIRE(RunShoal("simulate S1 --no-monitors --out '" + out.string() + "'", dir / "log") == 0);
    REQUIRE(Leftovers(dir.path()) == 0);
  }
  REQUIRE(Names(out) == files);
  REQUIRE(ReadText(out / "timeseries.csv") == before);
}

TEST_CASE("OutputFolder: an --out that is the working folder is exit 2 before the run", "[hardening][cli]") {
  TempDir dir("shoal_of_cwd");
  const std::string command = "cd '" + dir.path().string() + "' && " + std::string(SHOAL_CLI) +
                              " simulate S1 --out . > log 2>&1";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 2);
  REQUIRE_THAT(ReadText(dir / "log"), Catch::Contains("--out = .: is the working folder or contains it"));
  REQUIRE(Names(dir.path()) == std::set<std::string>{"log"});
}

}  // namespace
}  // namespace shoal
