// Ctrl-C during a tune search (checks/cli/interrupt.h).
#include "checks/cli/interrupt.h"

#include <unistd.h>

#include <csignal>

namespace shoal::cli {

namespace {

std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free);

// The handler before the search's (the output folder's clean-up): the second Ctrl-C goes there.
struct sigaction g_previous_interrupt {};

extern "C" void OnInterrupt(int /*signal*/) {
  g_interrupt.store(true);
  ::sigaction(SIGINT, &g_previous_interrupt, nullptr);  // a second Ctrl-C ends the process
  constexpr char kMessage[] =
      "\ntune: interrupted: finishing the candidates being certified, then writing tune's partial "
      "report (tune.json)\n";
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

}  // namespace

const std::atomic<bool>* SearchInterruptFlag() { return &g_interrupt; }

void InterruptDuringSearch(bool searching) {
  if (!searching) {
    sigaction(SIGINT, &g_previous_interrupt, nullptr);
    return;
  }
  g_interrupt.store(false);
  struct sigaction action {};
  action.sa_handler = OnInterrupt;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &g_previous_interrupt);
}

}  // namespace shoal::cli
