#pragma once
/// @file
/// Ctrl-C during a tune search, for the commands that run one (`shoal tune`, and `shoal report`
/// in its tune stage): the first SIGINT asks the search to stop at a candidate boundary, so that a
/// partial report marked "interrupted" is written; the handler is installed just before the search
/// and removed just after it, so a second Ctrl-C, or one outside the search, goes to the handler it
/// replaced (the output folder's clean-up) and ends the process as usual.

#include <atomic>

namespace shoal::cli {

/// Set by the handler; commands::CommandIo::interrupt points here.
const std::atomic<bool>* SearchInterruptFlag();

/// commands::CommandIo::around_search: installs the handler (searching = true, clearing the flag)
/// or restores the one it replaced (false).
void InterruptDuringSearch(bool searching);

}  // namespace shoal::cli
