#pragma once
/// @file
/// A Prop. 4.2 certificate's leaf cover as a Coq proof (issue 15, part 4; proofs/prop42.md).
///
/// The export writes one Coq file, checked by `coqc` with CoqInterval (Debian packages `coq`,
/// `libcoq-interval`), a formally verified interval arithmetic. It shares nothing with the
/// certifier but the file: the certificate is read by the checker's reader, and the obligation is
/// written from the thesis's statement as the MPFI checker has it (checker.h),
///   f(r, phi) = r (W - theta q(phi) tanh(r/n)),  q = k11 cos^2 + 2 k12 cos sin + k22 sin^2,
/// with tanh written through exp (tanh x = 1 - 2/(exp(2x) + 1)). The file states, with every
/// number the certificate's exact binary value (a hexadecimal real):
/// - `leaf_i`: f < 0 on leaf i (every theta, W and gain in the inputs' ranges), proved by the
///   `interval` tactic;
/// - `node_j`: f < 0 on a piece of the region, from its two halves (a case split at a leaf edge)
///   or from the leaf it lies in (`lra` for the bounds);
/// - `prop42_decrease` (the cover lemma): f < 0 for every r_in <= r <= outer_radius and every
///   0 <= phi <= 2 pi, which is the certificate's lyapunov_decrease_bnb claim;
/// - `input_restriction_4_16`: 0 < theta lambda_min(K) - W over the inputs, and
/// `K_positive_definite`;
/// - `ultimate_bounds_cover`: the stated ultimate bounds are at least the cover's inner radius
///   (plus max |delta| for |e|).
/// `Print Assumptions prop42_decrease` at the end lists what the proof rests on: the axioms of
/// Coq's real numbers and nothing the file assumes.

#include <string>
#include <vector>

namespace shoal::checker {

struct CoqExport {
  bool ok{false};                     ///< the text is complete; false: `failures` says why
  std::vector<std::string> failures;  ///< each names the field, the leaf or the uncovered box
  std::string text;                   ///< the Coq file
  long leaves{0};                     ///< leaf lemmas
  long cuts{0};                       ///< case splits of the cover lemma
  /// What the proved claim rests on: the certificate's standing of its input bounds ("proved", or
  /// "conditional: rests on bound.u_tilde (measured), ..."). Coq proves the decrease for the
  /// bounds as stated; it does not prove the bounds.
  std::string standing;
};

/// Writes the Coq file of a passed Prop. 4.2 certificate with a cover. `source` names the
/// certificate in the file's header. A file whose leaves leave a hole in the region is refused
/// here (no proof of the cover lemma can be written); whether f < 0 holds on each leaf is left to
/// coqc.
CoqExport ExportProp42ToCoq(const std::string& json_text, const std::string& source);

/// The lemma of an exported file that coqc's message points at: the name of the last Lemma or
/// Theorem that starts at or before the "line N" of the location that precedes coqc's "Error:",
/// e.g. "leaf_12"; empty when the output names no line of the file.
std::string CoqFailedLemma(const std::string& text, const std::string& coqc_output);

}  // namespace shoal::checker
