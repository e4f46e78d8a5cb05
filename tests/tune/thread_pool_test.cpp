// The one thread pool (checks/parallel/thread_pool.h).
#include "checks/parallel/thread_pool.h"

#include <atomic>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

namespace shoal::parallel {
namespace {

TEST_CASE("ThreadPool: every index runs once, into its own slot, whatever the thread count",
          "[parallel]") {
  for (int threads : {1, 2, 7, 64}) {
    CAPTURE(threads);
    std::vector<std::atomic<int>> runs(1000);
    REQUIRE(ForEachIndex(runs.size(), threads, [&](std::size_t i) { ++runs[i]; }) == runs.size());
    for (const std::atomic<int>& r : runs) REQUIRE(r.load() == 1);
    const std::vector<std::size_t> squares =
        ParallelMap<std::size_t>(100, threads, [](std::size_t i) { return i * i; });
    for (std::size_t i = 0; i < squares.size(); ++i) REQUIRE(squares[i] == i * i);
  }
  REQUIRE(ForEachIndex(0, 4, [](std::size_t) { FAIL("no index"); }) == 0);
  REQUIRE(ForEachIndex(3, 0, [](std::size_t) {}) == 3);  // fewer than one thread is one
}

TEST_CASE(
    "ThreadPool: the lowest failed index is rethrown after the others end, and no new index starts",
    "[parallel]") {
  std::atomic<int> started{0};
  const auto task = [&](std::size_t i) {
    ++started;
    if (i == 3 || i == 5) throw std::runtime_error("index " + std::to_string(i));
  };
  REQUIRE_THROWS_WITH(ForEachIndex(10, 1, task), "index 3");
  REQUIRE(started.load() == 4);  // one thread: 0..3, then nothing new
  started = 0;
  REQUIRE_THROWS_WITH(ForEachIndex(100000, 4, task), "index 3");
  REQUIRE(started.load() < 100000);
}

TEST_CASE("ThreadPool: a stop flag ends it at an index boundary", "[parallel]") {
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  const std::size_t done = ForEachIndex(
      1000, 2,
      [&](std::size_t) {
        if (++ran == 10) stop = true;
      },
      &stop);
  REQUIRE(done >= 10);
  REQUIRE(done < 1000);
  REQUIRE(done == static_cast<std::size_t>(ran.load()));
  REQUIRE(ThreadCount(3) == 3);
  REQUIRE(ThreadCount(0) >= 1);
}

}  // namespace
}  // namespace shoal::parallel
