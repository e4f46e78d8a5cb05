#pragma once
/// @file
/// Certified gain selection (`shoal tune`), first slice: a search over boxes of the outer-loop
/// gains (K = diag(k, k), n, delta) in which every box is accepted or rejected as a whole by the
/// interval certificate of Prop. 4.2 (proofs/prop42.h), for stated input bounds. The objective is
/// the certified ultimate bound on |e| (4.17) over the box (its supremum), so the chosen gains come
/// with a certificate that holds for every gain in their box.
///
/// Strategy: a coarse grid of boxes, then local refinement: the best certified box is split in
/// two along every dimension and its 8 children are certified, for a number of rounds. While no
/// box is certified, the undecided boxes of the last round (the certificate's budget was spent:
/// the box is too wide, not necessarily bad) are split instead, the most promising four first. Each
/// candidate's verdict is cached by its box. Candidates are certified on a pool of threads and
/// collected by index, so the result does not depend on the thread count.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "proofs/certificate.h"

namespace shoal::tune {

/// A closed range [lo, hi] of one gain.
struct Range {
  double lo{0.0};
  double hi{0.0};
};

struct TuneSpec {
  Range k{0.2, 1.0};        ///< K = diag(k, k) (1/s)
  Range n{2.0, 10.0};       ///< (m)
  Range delta{-0.5, -0.01}; ///< (m), < 0
  int divisions{3};         ///< coarse grid: boxes per dimension (>= 1)
  int refinements{2};       ///< rounds of refinement of the best box (>= 0)
  double theta{0.5};        ///< theta of Prop. 4.2
  // Input bounds of (4.12)-(4.16), assumed to hold for every candidate.
  double u_tilde{0.0};
  double v{0.0};
  double d_tilde{0.0};
  int max_boxes{20000};  ///< branch-and-bound budget of each certificate (small: wide boxes are split)
  int threads{1};         ///< >= 1; the result does not depend on it
};

/// One certified (or rejected) box of gains.
struct Candidate {
  proofs::Bounds k, n, delta;
  proofs::Verdict verdict{proofs::Verdict::kInconclusive};
  double bound_e{0.0};  ///< certified sup of the ultimate bound on |e| over the box (passed only)
  int round{0};         ///< 0: coarse grid; r > 0: refinement round r
};

struct TuneResult {
  std::vector<Candidate> candidates;  ///< every box certified, in evaluation order
  bool found{false};                  ///< some box passed
  Candidate best;                     ///< the passed box with the smallest bound_e
  proofs::Certificate certificate;    ///< the best box's certificate (holds for the whole box)
  double seconds{0.0};
  /// The search was stopped by `stop` (Ctrl-C): `candidates` holds the boxes certified until then
  /// (a round stopped part-way keeps the candidates it finished), `best` is the best of them.
  bool interrupted{false};
};

/// @throws ParameterError naming the field for empty or reversed ranges, non-finite values,
/// delta ranges that reach 0, non-positive k or n, divisions < 1, refinements < 0, threads < 1,
/// theta outside (0, 1), negative input bounds or a non-positive budget.
void ValidateTuneSpec(const TuneSpec& spec);

/// Called after each round with (candidates done, candidates in the round, round).
using TuneProgress = std::function<void(int done, int total, int round)>;

/// Runs the search. Never reports a box as certified unless its Prop. 4.2 certificate passed
/// for the whole box. When `stop` becomes true (a SIGINT handler sets it) the search stops at a
/// candidate boundary: no new candidate is started, the ones being certified finish, and the
/// result is marked interrupted. Under MPI the ranks agree on stopping at the end of a round.
/// @throws ParameterError as ValidateTuneSpec.
TuneResult Tune(const TuneSpec& spec, const TuneProgress& progress = {}, const std::atomic<bool>* stop = nullptr);

}  // namespace shoal::tune
