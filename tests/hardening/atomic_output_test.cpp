// A bad input leaves no half-written output (issue 9): files go through a temporary and a
// rename (core/io/atomic_file.h), and a rejected scenario writes nothing at all.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "core/io/atomic_file.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace shoal {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::TempDir;
const auto& Shoal = testing::RunShoal;

// Names in `dir` that start with ".": the temporaries WriteFileAtomically would leave behind.
int Temporaries(const fs::path& dir) {
  int count = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().rfind('.', 0) == 0) ++count;
  }
  return count;
}

TEST_CASE("AtomicOutput: a write that cannot finish leaves the old file and no temporary",
          "[hardening][io]") {
  TempDir dir("shoal_atomic");
  // The target is a folder: the rename fails after the temporary was written.
  fs::create_directories(dir.path() / "taken" / "inside");
  REQUIRE_THROWS_WITH(io::WriteFileAtomically(dir / "taken", "new"), Catch::Contains("taken"));
  REQUIRE(fs::is_directory(dir.path() / "taken" / "inside"));
  // The parent is a file: nothing can be created under it.
  std::ofstream(dir / "plain") << "old";
  REQUIRE_THROWS_AS(io::WriteFileAtomically(dir / "plain/child.csv", "new"), io::FileError);
  REQUIRE(ReadText(dir / "plain") == "old");
  REQUIRE(Temporaries(dir.path()) == 0);
  // And a write that works replaces the whole file.
  io::WriteFileAtomically(dir / "plain", "new");
  REQUIRE(ReadText(dir / "plain") == "new");
  REQUIRE(Temporaries(dir.path()) == 0);
}

TEST_CASE("AtomicOutput: shoal simulate on a bad scenario exits 2 and writes nothing",
          "[hardening][cli]") {
  TempDir dir("shoal_atomic_cli");
  const std::string corpus = std::string(SHOAL_SOURCE_DIR) + "/tests/data/scenarios/";
  for (const char* file :
       {"bad_truncated.yaml", "bad_non_utf8_name.yaml", "bad_deep_nesting_flow.yaml",
        "bad_huge_vehicle_count.yaml", "bad_formation_cycle.yaml"}) {
    INFO(file);
    const fs::path out = dir.path() / file;
    REQUIRE(Shoal("simulate '" + corpus + file + "' --out '" + out.string() + "'", dir / "log") ==
            2);
    REQUIRE_THAT(ReadText(dir / "log"), Catch::Contains(file));
    REQUIRE((!fs::exists(out) || fs::is_empty(out)));
  }
  // Files already in the output folder survive a failed run untouched.
  const fs::path out = dir.path() / "kept";
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{\"earlier\": true}";
  REQUIRE(Shoal("simulate '" + corpus + "bad_nan_speed.yaml' --out '" + out.string() + "'",
                dir / "log") == 2);
  REQUIRE(ReadText(out / "summary.json") == "{\"earlier\": true}");
  REQUIRE(Temporaries(out) == 0);
}

}  // namespace
}  // namespace shoal
