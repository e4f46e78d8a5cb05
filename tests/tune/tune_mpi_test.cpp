// `mpirun -np 2 shoal tune` against the single-process run (docs/tune.md, "MPI"), and the sharding
// helper of checks/parallel/mpi_shard.h on one process.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "checks/parallel/mpi_shard.h"
#include "tests/common/files.h"
#include "tests/common/shoal_cli.h"

namespace {

namespace fs = std::filesystem;

TEST_CASE("MpiShard: rank r of N owns the indices i = r mod N, and one process owns them all",
          "[tune][mpi]") {
  std::vector<int> owner(10, -1);
  for (int r = 0; r < 3; ++r) {
    for (std::size_t i = 0; i < owner.size(); ++i) {
      if (shoal::parallel::Owns(i, r, 3)) {
        REQUIRE(owner[i] == -1);
        owner[i] = r;
      }
    }
  }
  for (std::size_t i = 0; i < owner.size(); ++i) REQUIRE(owner[i] == static_cast<int>(i % 3));
  // One process (the test is not started by mpirun): ShardedMap is the local map, in order.
  REQUIRE(shoal::parallel::Size() == 1);
  const std::vector<std::string> out =
      shoal::parallel::ShardedMap(5, [](const std::vector<std::size_t>& mine) {
        std::vector<std::string> r;
        r.reserve(mine.size());
        for (std::size_t i : mine) r.push_back(std::string(i, 'x'));
        return r;
      });
  REQUIRE(out == std::vector<std::string>{"", "x", "xx", "xxx", "xxxx"});
  REQUIRE_THROWS(shoal::parallel::AllGatherByIndex(3, {"a"}));
}

TEST_CASE("TuneMpi: mpirun -np 2 shoal tune writes the single-process files byte for byte",
          "[tune][mpi][cli]") {
  const shoal::testing::TempDir tmp("shoal_tune_mpi");
  // 1 coarse box and its 8 children: the refinement round is split 4 + 4 over the two ranks. The
  // mix objective simulates every certified box, so the simulated numbers cross the ranks too.
  const std::string args =
      "tune S1 --k 0.6,0.604 --n 4.98,5.02 --delta=-0.0201,-0.0199 --u-tilde 0.2 --v 0.03 "
      "--divisions 1 --refinements 1 --threads 1 --objective mix";
  const fs::path one = tmp.path() / "one", two = tmp.path() / "two";
  REQUIRE(shoal::testing::RunShoal(args + " --out '" + one.string() + "'",
                                   tmp.path() / "one.log") == 0);
  std::string skipped;
  const auto run = shoal::testing::RunShoalUnderMpirun(args + " --out '" + two.string() + "'",
                                                       tmp.path() / "two.log", 2, &skipped);
  if (!run) {
    WARN(skipped);
    return;
  }
  const std::string& text = run->output;
  INFO(text);
  REQUIRE(run->code == 0);
  REQUIRE(text.find("tune: 2 MPI ranks") != std::string::npos);
  for (const char* file : {"tune.json", "certificate.json", "tuned-scenario.yaml"}) {
    INFO(file);
    REQUIRE(shoal::testing::ReadText(two / file) == shoal::testing::ReadText(one / file));
  }
  // Only rank 0 prints the result.
  std::size_t lines = 0;
  for (std::size_t p = text.find("tuned: k ="); p != std::string::npos;
       p = text.find("tuned: k =", p + 1))
    ++lines;
  REQUIRE(lines == 1);
}

}  // namespace
