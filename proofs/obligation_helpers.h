#pragma once
/// @file
/// Small helpers shared by the certificates (internal to proofs/): conversions between the
/// stored Bounds and Interval, the verdict of a margin, and 2x2 symmetric eigenvalues.
/// Include after proofs/interval/interval.h.

#include <string>

#include "core/common/validate.h"
#include "proofs/certificate.h"
#include "proofs/interval/interval.h"

namespace shoal::proofs::internal {

inline Interval ToInterval(const Bounds& b) { return Interval(b.lo, b.hi); }
inline Bounds ToBounds(const Interval& x) { return {x.lo(), x.hi()}; }

/// Passed when the margin is certainly > 0, failed when certainly <= 0, else inconclusive.
inline Verdict Decide(const Interval& margin) { return DecideMargin(ToBounds(margin)); }

/// Eigenvalues of the symmetric [[a, b], [b, c]]: (a + c)/2 -+ sqrt(((a - c)/2)^2 + b^2).
inline Interval LambdaMinSymmetric2(const Interval& a, const Interval& b, const Interval& c) {
  const Interval half_diff = (a - c) * 0.5;
  return (a + c) * 0.5 - sqrt(sqr(half_diff) + sqr(b));
}
inline Interval LambdaMaxSymmetric2(const Interval& a, const Interval& b, const Interval& c) {
  const Interval half_diff = (a - c) * 0.5;
  return (a + c) * 0.5 + sqrt(sqr(half_diff) + sqr(b));
}

/// Records a branch and bound's outcome on its obligation: failed at a counterexample (`worst` its
/// certain lower bound of the violated quantity, kept in `detail` by the caller), passed when no
/// box is left undecided (`worst` the largest upper bound over the decided boxes), else
/// inconclusive with the budget named. The margin is -worst (> 0 when it holds).
inline void RecordSearch(Obligation* o, bool counterexample, std::size_t undecided, double worst, long evaluated,
                         long budget) {
  if (counterexample) {
    o->verdict = Verdict::kFailed;
    o->margin = {-worst, -worst};
  } else if (undecided == 0 && evaluated > 0) {
    o->verdict = Verdict::kPassed;
    o->margin = {-worst, -worst};
    o->detail = std::to_string(evaluated) + " boxes";
  } else {
    // A search that evaluated nothing proves nothing, even with nothing left undecided.
    o->verdict = Verdict::kInconclusive;
    o->margin = {0.0, 0.0};
    o->detail = evaluated == 0 ? std::string("no box was searched")
                               : "budget of " + std::to_string(budget) + " boxes spent with " + std::to_string(undecided) +
                                     " undecided";
  }
}

/// "[lo, hi]" for messages.
inline std::string Show(const Bounds& b) { return ToString(b); }

}  // namespace shoal::proofs::internal
