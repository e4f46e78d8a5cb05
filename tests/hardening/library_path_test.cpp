// The tool loads its libraries from the system's directories only, never from the folder it is run
// in (CWE-426). CMake's build-tree RUNPATH once held the OpenMPI directory padded with an empty
// entry ("dir:"), and an empty entry is the current directory: a libgmp.so.10 planted in the folder
// a user ran build/bin/shoal from would have been loaded (CMakeLists.txt, CMAKE_SKIP_BUILD_RPATH).
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/common/files.h"

namespace {

namespace fs = std::filesystem;

// What `readelf -d` prints of the tool's dynamic section (binutils comes with the compiler).
std::string DynamicSection(const std::string& binary) {
  std::string out;
  FILE* pipe = ::popen(("readelf -d '" + binary + "' 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  REQUIRE(::pclose(pipe) == 0);
  return out;
}

std::vector<std::string> Matches(const std::string& text, const std::regex& pattern) {
  std::vector<std::string> out;
  for (std::sregex_iterator it(text.begin(), text.end(), pattern), end; it != end; ++it)
    out.push_back((*it)[1].str());
  return out;
}

TEST_CASE(
    "Hardening: the tool's RUNPATH has no empty entry, and a library planted in the working "
    "folder is not loaded",
    "[hardening][cli]") {
  const std::string dynamic = DynamicSection(SHOAL_CLI);
  INFO(dynamic);
  const std::vector<std::string> needed =
      Matches(dynamic, std::regex(R"(\(NEEDED\)\s+Shared library: \[([^\]]+)\])"));
  REQUIRE(needed.size() > 5);  // Ipopt, yaml-cpp, GMP, MPFR, ...: the section was read
#ifdef SHOAL_MPI_ON_DEMAND
  // OpenMPI is opened only under an MPI launcher (checks/parallel/mpi_shard.cc): a plain run does
  // not load its eight libraries (about 3 ms of every start-up, bench/README.md).
  for (const std::string& name : needed) {
    INFO(name);
    REQUIRE(name.rfind("libmpi", 0) == std::string::npos);
  }
#endif
  for (const std::string& paths : Matches(
           dynamic, std::regex(R"(\((?:RUNPATH|RPATH)\)\s+Library r(?:un)?path: \[([^\]]*)\])"))) {
    INFO("run path: [" << paths << "]");
    REQUIRE(!paths.empty());
    REQUIRE(paths.front() != ':');
    REQUIRE(paths.back() != ':');
    REQUIRE(paths.find("::") == std::string::npos);
  }
  // Behaviour, not only the section: a folder holding a broken copy of every library the tool
  // names. The loader stops with "file too short" if it opens one.
  const shoal::testing::TempDir tmp("shoal_planted_libs");
  for (const std::string& name : needed) {
    std::ofstream(tmp.path() / name) << "not a shared object\n";
  }
  const fs::path log = tmp.path() / "version.log";
  const std::string command = "cd '" + tmp.path().string() + "' && '" + std::string(SHOAL_CLI) +
                              "' --version > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  INFO(shoal::testing::ReadText(log));
  REQUIRE(status == 0);
  REQUIRE(shoal::testing::ReadText(log).find("shoal ") == 0);
}

}  // namespace
