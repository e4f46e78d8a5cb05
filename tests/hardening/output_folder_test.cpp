// Whole-run atomicity (issue 21): a command's output folder is staged beside its target and
// replaced in one rename, one run at a time (a lock), with nothing left by a killed run after
// the next one (core/io/output_folder.h).
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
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
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    names.insert(e.path().filename().string());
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
    io::OutputFolder folder(target, "test");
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
  REQUIRE(ReadText(target + "/.shoal-files") == "test\ta.csv\ntest\tb.svg\n");
  REQUIRE(Leftovers(dir.path()) == 0);
}

TEST_CASE("OutputFolder: a replaced folder drops the old run's files and keeps everyone else's",
          "[hardening][io]") {
  TempDir dir("shoal_of_replace");
  const std::string target = dir / "run";
  {
    io::OutputFolder folder(target, "test");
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
    io::OutputFolder folder(target, "test");
    Write(folder.staging() + "/timeseries.csv", "new");
    folder.Commit();
  }
  REQUIRE(Names(target) ==
          std::set<std::string>{".shoal-files", "notes.txt", "timeseries.csv", "tune"});
  REQUIRE(ReadText(target + "/timeseries.csv") == "new");
  REQUIRE(ReadText(target + "/notes.txt") == "mine");
  REQUIRE(ReadText(target + "/tune/tune.json") == "{}");
  // Carried over, not listed: the next run keeps them again.
  REQUIRE(ReadText(target + "/.shoal-files") == "test\ttimeseries.csv\n");
  REQUIRE(Leftovers(dir.path()) == 0);

  // A folder no shoal run wrote keeps everything the run does not replace.
  const std::string plain = dir / "plain";
  fs::create_directories(plain);
  Write(plain + "/summary.json", "theirs");
  Write(plain + "/data.bin", "theirs");
  {
    io::OutputFolder folder(plain, "test");
    Write(folder.staging() + "/summary.json", "ours");
    folder.Commit();
  }
  REQUIRE(ReadText(plain + "/summary.json") == "ours");
  REQUIRE(ReadText(plain + "/data.bin") == "theirs");
}

TEST_CASE("OutputFolder: a run that does not commit leaves the target as it was",
          "[hardening][io]") {
  TempDir dir("shoal_of_abort");
  const std::string target = dir / "run";
  fs::create_directories(target);
  Write(target + "/summary.json", "earlier");
  std::string staging;
  try {
    io::OutputFolder folder(target, "test");
    staging = folder.staging();
    Write(staging + "/summary.json", "half of a new run");
    throw std::runtime_error("the run failed");
  } catch (const std::runtime_error&) {}
  REQUIRE(!staging.empty());
  REQUIRE(!fs::exists(staging));
  REQUIRE(Names(target) == std::set<std::string>{"summary.json"});
  REQUIRE(ReadText(target + "/summary.json") == "earlier");
}

TEST_CASE("OutputFolder: one run at a time, and a killed run's leftovers go with the next",
          "[hardening][io]") {
  TempDir dir("shoal_of_lock");
  const std::string target = dir / "run";
  {
    io::OutputFolder first(target, "test");
    // flock locks belong to the open file, so a second open in the same process conflicts too.
    REQUIRE_THROWS_WITH(io::OutputFolder(target, "test", "--out"),
                        Catch::Contains("--out = " + target +
                                        ": another shoal run is writing this folder (process " +
                                        std::to_string(::getpid()) + ")"));
    REQUIRE_THROWS_AS(io::FolderLock(target, "--out"), io::FileError);
    REQUIRE_NOTHROW(io::OutputFolder(dir / "other", "test"));  // another target is another lock
  }
  REQUIRE_NOTHROW(io::FolderLock(target, "--out"));  // released with the first
  // What a SIGKILL leaves: a staging folder (and an old tree) beside the target.
  fs::create_directories(dir.path() / ".run.staging-00000000deadbeef" / "sub");
  Write((dir.path() / ".run.staging-00000000deadbeef" / "sub" / "x").string(), "x");
  fs::create_directories(dir.path() / ".run.old-00000000deadbeef");
  fs::create_directories(dir.path() /
                         ".runner.staging-00000000deadbeef");  // another target's: kept
  {
    io::OutputFolder folder(target, "test");
    REQUIRE(Leftovers(dir.path()) == 2);  // this run's staging and the other target's
    folder.Commit();
  }
  REQUIRE(Names(dir.path()) == std::set<std::string>{".other.lock", ".run.lock",
                                                     ".runner.staging-00000000deadbeef", "run"});
}

TEST_CASE("OutputFolder: refused targets name the option and the reason", "[hardening][io]") {
  TempDir dir("shoal_of_refused");
  REQUIRE_THROWS_WITH(io::OutputFolder("", "test"),
                      Catch::Contains("--out = '': must name a folder"));
  Write(dir / "file", "x");
  REQUIRE_THROWS_WITH(io::OutputFolder(dir / "file", "test"), Catch::Contains("is not a folder"));
  REQUIRE_THROWS_WITH(io::OutputFolder(dir / "file/below", "test"),
                      Catch::Contains("cannot create the folder"));
  // The working folder or one that contains it would be swapped away under the shell.
  REQUIRE_THROWS_WITH(io::OutputFolder(".", "test"),
                      Catch::Contains("is the working folder or contains it"));
  REQUIRE_THROWS_WITH(io::OutputFolder(fs::current_path().parent_path().string(), "test"),
                      Catch::Contains("is the working folder or contains it"));
  // A symbolic link to a folder: the folder it points to is replaced, the link stays.
  fs::create_directories(dir.path() / "real");
  fs::create_directory_symlink(dir.path() / "real", dir.path() / "link");
  {
    io::OutputFolder folder(dir / "link", "test");
    Write(folder.staging() + "/a", "a");
    folder.Commit();
  }
  REQUIRE(fs::is_symlink(dir.path() / "link"));
  REQUIRE(ReadText(dir / "real/a") == "a");
}

TEST_CASE("OutputFolder: two commands share a folder, each replacing only its own files",
          "[hardening][io]") {
  TempDir dir("shoal_of_share");
  const std::string target = dir / "S1";  // simulate and geometry both default to out/<scenario>
  {
    io::OutputFolder folder(target, "simulate");
    Write(folder.staging() + "/timeseries.csv", "run 1");
    Write(folder.staging() + "/monitors.svg", "run 1");
    folder.Commit();
  }
  {
    io::OutputFolder folder(target, "geometry");
    Write(folder.staging() + "/geometry.json", "geometry 1");
    folder.Commit();
  }
  REQUIRE(Names(target) ==
          std::set<std::string>{".shoal-files", "geometry.json", "monitors.svg", "timeseries.csv"});
  REQUIRE(ReadText(target + "/.shoal-files") ==
          "geometry\tgeometry.json\nsimulate\tmonitors.svg\nsimulate\ttimeseries.csv\n");
  {
    io::OutputFolder folder(target, "simulate");  // this time without monitors
    Write(folder.staging() + "/timeseries.csv", "run 2");
    folder.Commit();
  }
  REQUIRE(Names(target) ==
          std::set<std::string>{".shoal-files", "geometry.json", "timeseries.csv"});
  REQUIRE(ReadText(target + "/timeseries.csv") == "run 2");
  REQUIRE(ReadText(target + "/geometry.json") == "geometry 1");
  REQUIRE(ReadText(target + "/.shoal-files") ==
          "geometry\tgeometry.json\nsimulate\ttimeseries.csv\n");
}

TEST_CASE("OutputFolder: a user's dotfiles and the folder's mode survive, temporaries do not",
          "[hardening][io]") {
  TempDir dir("shoal_of_keep");
  const std::string target = dir / "run";
  fs::create_directories(target);
  Write(target + "/.notes.old-2023", "mine");  // looks like a temporary, is not one
  Write(target + "/.env.tmp-backup", "mine");
  Write(target + "/.a.csv.tmp-0123456789abcdef", "x");  // an earlier version's temporary
  Write(target + "/.b.staging-0123456789abcdef", "x");
  fs::permissions(target,
                  fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec);  // 0750
  {
    io::OutputFolder folder(target, "test");
    Write(folder.staging() + "/a.csv", "new");
    folder.Commit();
  }
  REQUIRE(Names(target) ==
          std::set<std::string>{".env.tmp-backup", ".notes.old-2023", ".shoal-files", "a.csv"});
  REQUIRE((fs::status(target).permissions() & fs::perms::all) ==
          (fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec));
}

TEST_CASE("OutputFolder: a replacement cut short between its two renames is put back",
          "[hardening][io]") {
  TempDir dir("shoal_of_restore");
  // What a SIGKILL between the fallback's renames leaves: the old folder aside, no target.
  fs::create_directories(dir.path() / ".run.old-00000000deadbeef");
  Write((dir.path() / ".run.old-00000000deadbeef" / "notes.txt").string(), "mine");
  {
    io::OutputFolder folder(dir / "run", "test");
    REQUIRE(ReadText(dir / "run/notes.txt") == "mine");  // back before the run starts
    Write(folder.staging() + "/a.csv", "new");
    folder.Commit();
  }
  REQUIRE(Names(dir.path() / "run") == std::set<std::string>{".shoal-files", "a.csv", "notes.txt"});
  REQUIRE(Leftovers(dir.path()) == 0);
}

TEST_CASE("OutputFolder: what a cut-short replacement leaves is never the copy that goes",
          "[hardening][io]") {
  TempDir dir("shoal_of_orphans");
  const std::string target = dir / "S1";
  {
    io::OutputFolder folder(target, "simulate");
    Write(folder.staging() + "/timeseries.csv", "run 1");
    folder.Commit();
  }
  // tune killed between its two renames: out/S1/tune is missing, out/S1/.tune.old-* holds it.
  fs::create_directories(target + "/.tune.old-00000000deadbeef");
  Write(target + "/.tune.old-00000000deadbeef/tune.json", "tuned");
  // A user's own lock file, not a folder's: neither locked nor rewritten.
  Write(target + "/.notes.lock", "mine");
  {
    io::OutputFolder folder(target, "simulate");  // the parent is replaced meanwhile
    Write(folder.staging() + "/timeseries.csv", "run 2");
    folder.Commit();
  }
  REQUIRE(ReadText(target + "/.tune.old-00000000deadbeef/tune.json") ==
          "tuned");  // carried, not dropped
  REQUIRE(ReadText(target + "/.notes.lock") == "mine");
  {
    io::OutputFolder tune(target + "/tune", "tune");  // tune's next start puts its folder back
    REQUIRE(ReadText(target + "/tune/tune.json") == "tuned");
  }
  // An old folder beside a target that exists again: its missing entries move in.
  const std::string run = dir / "run";
  fs::create_directories(run);
  Write(run + "/new.csv", "new");
  fs::create_directories(dir.path() / ".run.old-00000000feedface");
  Write((dir.path() / ".run.old-00000000feedface" / "notes.txt").string(), "mine");
  Write((dir.path() / ".run.old-00000000feedface" / "new.csv").string(), "old");
  {
    io::OutputFolder folder(run, "test");
    REQUIRE(ReadText(run + "/notes.txt") == "mine");
    REQUIRE(ReadText(run + "/new.csv") == "new");
  }
  // A symbolic link to nothing is refused (renaming would replace the link).
  fs::create_directory_symlink(dir.path() / "nowhere", dir.path() / "dangling");
  REQUIRE_THROWS_WITH(io::OutputFolder(dir / "dangling", "test"),
                      Catch::Contains("is a symbolic link to nothing"));
}

TEST_CASE("OutputFolder: a folder with a nested run in progress is not replaced",
          "[hardening][io]") {
  TempDir dir("shoal_of_nested");
  const std::string target = dir / "S1";
  {
    io::OutputFolder folder(target, "simulate");
    Write(folder.staging() + "/timeseries.csv", "run 1");
    folder.Commit();
  }
  {
    io::OutputFolder tune(target + "/tune", "tune");  // tune S1 running, into out/S1/tune
    REQUIRE_THROWS_WITH(
        io::OutputFolder(target, "simulate"),
        Catch::Contains("holds a folder another run is writing") && Catch::Contains("/tune"));
    Write(tune.staging() + "/tune.json", "{}");
    tune.Commit();
  }
  {
    io::OutputFolder folder(target, "simulate");
    // The nested run starts after this one did: the commit takes the nested locks, and refuses.
    auto nested = std::make_unique<io::OutputFolder>(target + "/tune", "tune");
    Write(folder.staging() + "/timeseries.csv", "run 2");
    REQUIRE_THROWS_WITH(folder.Commit(), Catch::Contains("holds a folder another run is writing"));
    nested.reset();
  }
  REQUIRE(ReadText(target + "/timeseries.csv") == "run 1");  // unchanged by the refused commit
  REQUIRE(ReadText(target + "/tune/tune.json") == "{}");
  REQUIRE(Leftovers(dir.path()) == 0);
}

// Starts `shoal <args>` in the background; returns its process id.
pid_t Spawn(const std::string& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string command =
        "exec " + std::string(SHOAL_CLI) + " " + args + " > '" + log.string() + "' 2>&1";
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

TEST_CASE("OutputFolder: shoal simulate killed or run twice at once leaves a consistent folder",
          "[hardening][cli]") {
  TempDir dir("shoal_of_cli");
  const fs::path out = dir.path() / "S1";
  REQUIRE(RunShoal("simulate S1 --no-monitors --out '" + out.string() + "'", dir / "log") == 0);
  const std::string before = ReadText(out / "timeseries.csv");
  const std::set<std::string> files = Names(out);
  REQUIRE(files.count("timeseries.csv") == 1);
  // A slow run to interrupt (dt = 10 us, the smallest allowed: 37 million steps, about 15 s
  // here and far longer under the sanitizers); it is killed within about 2 s.
  const std::string slow =
      "simulate S1 --set dt=0.00001 --set output_rate=10 --out '" + out.string() + "'";

  SECTION("SIGTERM: the staging folder is removed and the earlier run's files are untouched") {
    const pid_t pid = Spawn(slow, dir.path() / "slow.log");
    REQUIRE(WaitForStaging(dir.path()));
    // A long run says where it is (issue 21: progress on long simulations), after its first second.
    bool progress = false;
    for (int i = 0; i < 6000 && !progress; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::ifstream in(dir.path() / "slow.log");
      const std::string text((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      progress = text.find("simulate: t = ") != std::string::npos &&
                 text.find(" s left") != std::string::npos;
    }
    REQUIRE(progress);
    // A second run into the same folder meanwhile: refused, exit 2, nothing written.
    REQUIRE(RunShoal("simulate S1 --out '" + out.string() + "'", dir / "second.log") == 2);
    REQUIRE_THAT(ReadText(dir / "second.log"),
                 Catch::Contains("another shoal run is writing this folder"));
    REQUIRE(::kill(pid, SIGTERM) == 0);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(WTERMSIG(status) == SIGTERM);
    REQUIRE(Leftovers(dir.path()) == 0);
  }
  SECTION(
      "SIGKILL: the staging folder stays until the next run into the folder, which removes it") {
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

TEST_CASE("OutputFolder: an --out that is the working folder is exit 2 before the run",
          "[hardening][cli]") {
  TempDir dir("shoal_of_cwd");
  const std::string command = "cd '" + dir.path().string() + "' && " + std::string(SHOAL_CLI) +
                              " simulate S1 --out . > log 2>&1";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 2);
  REQUIRE_THAT(ReadText(dir / "log"),
               Catch::Contains("--out = .: is the working folder or contains it"));
  REQUIRE(Names(dir.path()) == std::set<std::string>{"log"});
}

}  // namespace
}  // namespace shoal
