#include "checks/parallel/thread_pool.h"

#include <algorithm>
#include <exception>
#include <thread>

namespace shoal::parallel {

int ThreadCount(int requested) {
  if (requested > 0) return requested;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware == 0 ? 1 : static_cast<int>(hardware);
}

std::size_t ForEachIndex(std::size_t count, int threads,
                         const std::function<void(std::size_t)>& task,
                         const std::atomic<bool>* stop) {
  std::vector<std::exception_ptr> errors(count);
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> ran{0};
  // The lowest index that failed so far: indices above it are not started, indices below it
  // always run (they were handed out before it), so the error rethrown is that of the lowest
  // failing index whatever the threads' timing.
  std::atomic<std::size_t> first_failed{count};
  auto work = [&] {
    for (std::size_t i = next++; i < count; i = next++) {
      if (i > first_failed.load() || (stop != nullptr && stop->load())) return;
      try {
        task(i);
      } catch (...) {
        errors[i] = std::current_exception();
        std::size_t seen = first_failed.load();
        while (i < seen && !first_failed.compare_exchange_weak(seen, i)) {}
      }
      ++ran;
    }
  };
  const std::size_t most = std::max<std::size_t>(count, 1);
  const int n =
      threads < 1 ? 1 : static_cast<int>(std::min(static_cast<std::size_t>(threads), most));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n - 1));
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return ran.load();
}

}  // namespace shoal::parallel
