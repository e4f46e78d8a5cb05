// Ctrl-C during `shoal tune`: the search stops at a candidate boundary and writes a partial,
// consistent report marked "interrupted" (docs/tune.md).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace {

namespace fs = std::filesystem;

std::string ReadIfAny(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST_CASE(
    "TuneCli: SIGINT stops the search at a candidate boundary and leaves a partial report marked "
    "interrupted",
    "[tune][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_sigint");
  const fs::path out = tmp.path() / "tune", log = tmp.path() / "tune.log";
  // 1 box, then 20 rounds of 8 children: far longer than the test waits.
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(SHOAL_CLI, SHOAL_CLI, "tune", "S1", "--k", "0.6,0.604", "--n", "4.98,5.02",
            "--delta=-0.0201,-0.0199", "--u-tilde", "0.2", "--v", "0.03", "--divisions", "1",
            "--refinements", "20", "--threads", "1", "--method", "bnb", "--out", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the first round (one box) is done (the handler is installed and the search is
  // running).
  const auto start = std::chrono::steady_clock::now();
  while (ReadIfAny(log).find("tune: round 0 [########################] 1/1") == std::string::npos &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(ReadIfAny(log).find("tune: round 0 [########################] 1/1") != std::string::npos);
  REQUIRE(::kill(pid, SIGINT) == 0);
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  const std::string text = ReadIfAny(log);
  INFO(text);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 130);
  REQUIRE(text.find("tune: interrupted after") != std::string::npos);
  const nlohmann::json report = nlohmann::json::parse(shoal::testing::ReadText(out / "tune.json"));
  REQUIRE(report["interrupted"] == true);
  REQUIRE(report["status"].get<std::string>().find("interrupted") != std::string::npos);
  const std::size_t n = report["candidates"].size();
  REQUIRE(n >= 1);
  REQUIRE(n < 1 + 8 * 20);
  for (const nlohmann::json& c : report["candidates"]) REQUIRE(c["verdict"] != nullptr);
  // The best box found so far comes with its certificate, which rechecks.
  REQUIRE(report["chosen"].is_object());
  REQUIRE(shoal::testing::RunShoal("recheck '" + (out / "certificate.json").string() + "'",
                                   tmp.path() / "recheck.log") == 0);
}

}  // namespace
