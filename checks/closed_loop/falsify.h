#pragma once
/// @file
/// A falsifier of the closed-loop certificate (proofs/closed_loop.h, issue 15): trajectories of
/// the certified loop started where its claims are tightest, integrated through the rest of the
/// mission, and checked against what the certificate says (proofs/closed-loop.md). It can show a
/// claim false (a counterexample), never prove it, and measures how far inside its bound the loop
/// stays (the falsify-versus-certify sandwich).
///
/// From the start of each segment k, with m its mode: points on the boundary {V_m = level[L]}
/// where V_m_dot / V_m is largest (a seeded projected ascent, as the planner's), and seeded
/// random points of that boundary. Each is integrated by RK4 on the certificate's field
/// (CalcPathFramePhysicalRates: the core's (4.7), (4.11), (4.22), (3.13), with constant exogenous
/// inputs drawn in their bounds) through segments k, k+1, ..., switching the curvature at each
/// segment's end. The claims checked, each with a relative tolerance for the integration error:
/// - while segment j lasts, V_(mode j)(x) <= level[L] (the set is forward invariant);
/// - at segment j's end, V_(mode j)(x) <= level[0] (the entry time fits in the segment; not at
///   the mission's end, which has no switch);
/// - so, from there, x is in the next mode's set (the entry obligation).
/// The continuous loop only (a sampled certificate, period > 0, is refused).

#include <cstdint>
#include <string>

#include "proofs/closed_loop.h"

namespace shoal::checks {

struct ClosedLoopFalsifyOptions {
  int ascent_starts{8};    ///< boundary points by ascent, per segment start (>= 0)
  int random_starts{8};    ///< random boundary points, per segment start (>= 0)
  double dt{0.01};         ///< the RK4 step (s), in (0, 0.1]
  double tolerance{1e-6};  ///< relative slack on each level for the integration error, in [0, 0.01]
  std::uint64_t seed{1};
};

struct ClosedLoopFalsification {
  int trajectories{0};
  double max_e_prime{0.0};  ///< the largest |e'| along every trajectory (m)
  double max_e{0.0};        ///< the largest |e| = |e' + [delta, 0]| (m)
  bool violated{false};     ///< some trajectory broke a claim: a counterexample to the certificate
  /// The first broken claim: the start (segment, kind, index), the time and the level.
  std::string violation;
};

/// @throws ParameterError for options out of range or a sampled certificate's inputs.
ClosedLoopFalsification FalsifyClosedLoop(const proofs::ClosedLoopInputs& inputs,
                                          const ClosedLoopFalsifyOptions& options = {});

}  // namespace shoal::checks
