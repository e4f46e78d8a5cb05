#pragma once
/// @file
/// The one thread pool of shoal's searches (tune, the Monte Carlo, the soak): the indices
/// [0, count) handed out one at a time to `threads` threads (the calling thread among them), each
/// result into its own slot, so the outcome does not depend on the thread count. The pool lives
/// for one call; nothing is shared between calls.

#include <atomic>
#include <cstddef>
#include <functional>
#include <vector>

namespace shoal::parallel {

/// `requested` threads, or the hardware's when it is 0 (at least 1).
int ThreadCount(int requested);

/// Runs task(i) for every i in [0, count) on min(threads, count) threads (at least 1). Once a
/// task throws, no index above it starts (every index below it runs); once `stop` becomes true,
/// no new index starts; the ones running finish. After every thread has ended, the exception of
/// the lowest failing index is rethrown (the same whatever the timing). Returns the number of
/// indices run (count unless stopped or failed).
std::size_t ForEachIndex(std::size_t count, int threads,
                         const std::function<void(std::size_t)>& task,
                         const std::atomic<bool>* stop = nullptr);

/// ForEachIndex collecting task(i) into slot i.
template <typename Result, typename Task>
std::vector<Result> ParallelMap(std::size_t count, int threads, const Task& task) {
  std::vector<Result> out(count);
  ForEachIndex(count, threads, [&](std::size_t i) { out[i] = task(i); });
  return out;
}

}  // namespace shoal::parallel
