#pragma once
/// @file
/// The branch choice of |x| at its non-smooth point, for the interval jets of jet2.h (of order 2
/// and 1). Every abs call of an evaluation is a "site", numbered in the
/// order of evaluation, so the same code path numbers the sites of a box and of its centre alike:
/// EncloseOverAbsBranches (jet2.h) records the sites whose argument straddles 0 on a box and then
/// forces one branch, +x or -x, at each of them, the same for the box (a Jet2) and for its centre
/// (a Jet2 of order 2 or 1), so that the Taylor form of each choice is that of one smooth function.

#include <cstdint>

namespace shoal::proofs {

struct AbsBranches {
  enum class Mode { kNatural, kRecord, kForce };
  Mode mode{Mode::kNatural};
  int site{0};                  ///< the next call's site number
  std::uint32_t straddling{0};  ///< kRecord: the sites whose argument contained 0
  std::uint32_t negative{0};    ///< kForce: at the straddling sites, 1 = the branch -x
  bool unexpected{false};  ///< kForce or kNatural met a straddle not recorded (or past site 31)
  std::uint32_t minus_taken{0};  ///< kRecord: the sites where -x was taken (argument <= 0)
};
/// The thread's current branch choice.
inline AbsBranches& CurrentAbsBranches() {
  thread_local AbsBranches branches;
  return branches;
}

/// What abs does at the next site: the branch forced there (kForce at a recorded site), else
/// the branch the argument's enclosure [lo, hi] decides, else (a straddle) kStraddle, recorded in
/// kRecord mode and flagged otherwise. The site counter advances in kRecord and kForce mode
/// (EncloseOverAbsBranches and its evaluations reset it); kNatural leaves it alone, so a thread's
/// long run of other certificates never overflows it.
enum class AbsSite { kPlus, kMinus, kStraddle };
inline AbsSite NextAbsSite(double lo, double hi) {
  AbsBranches& b = CurrentAbsBranches();
  if (b.mode == AbsBranches::Mode::kNatural) {
    if (lo >= 0.0) return AbsSite::kPlus;
    if (hi <= 0.0) return AbsSite::kMinus;
    b.unexpected = true;
    return AbsSite::kStraddle;
  }
  const int site = b.site++;
  const bool known = site < 32;
  const bool recorded = known && ((b.straddling >> site) & 1U) != 0U;
  if (b.mode == AbsBranches::Mode::kForce && recorded)
    return ((b.negative >> site) & 1U) != 0U ? AbsSite::kMinus : AbsSite::kPlus;
  // kRecord: a site an earlier evaluation of this pass recorded (the box, before its centre) takes
  // +x, the branch of choice 0, so that the recording pass is choice 0's evaluation where no
  // evaluation took -x at a site recorded later (minus_taken; EncloseOverAbsBranches checks).
  if (recorded) return AbsSite::kPlus;
  if (lo >= 0.0) return AbsSite::kPlus;
  if (hi <= 0.0) {
    if (b.mode == AbsBranches::Mode::kRecord && known) b.minus_taken |= 1U << site;
    return AbsSite::kMinus;
  }
  if (b.mode == AbsBranches::Mode::kRecord && known) {
    b.straddling |= 1U << site;
  } else {
    b.unexpected = true;
  }
  return AbsSite::kStraddle;
}

}  // namespace shoal::proofs
