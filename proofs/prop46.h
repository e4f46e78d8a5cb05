#pragma once
/// @file
/// Prop. 4.6 with explicit numbers: the closed loop of the outer law (4.11) and the inner law
/// (4.22) on the MEDUSA model (3.13), in the error state x = (e', nu_tilde) in R^5 with
/// V = 1/2 e'^T e' + 1/2 nu_tilde^T M nu_tilde (4.29).
///
/// The thesis only proves that suitable gains exist. This certificate takes concrete gains, a
/// model and bounded input sets for R^T d_hat, R^T d_tilde and R^T d_hat_dot, and proves by
/// interval branch-and-bound, on the core's own exact V_dot (CalcClosedLoopRates), that
/// V_dot < 0 on the shell c <= V <= c_outer for every admissible input. With c_outer = c (the
/// default) that is the level set V = c, so {V <= c} is forward invariant: every trajectory that
/// starts in it keeps |e'| <= sqrt(2c) and |nu_tilde_i| <= sqrt(2c / M_ii). With c_outer > c it
/// also proves that trajectories from {V <= c_outer} enter {V <= c} (c is an ultimate bound).
///
/// Beside it, the thesis-style constants of (4.34)-(4.36) (norm bounds, Young's inequality) are
/// computed for the same numbers, as a cross-check of how conservative the paper argument is.

#include <string>

#include "core/model/medusa_model.h"
#include <optional>

#include "proofs/certificate.h"

namespace shoal::proofs {

struct Prop46Inputs {
  // Gains (4.11), (4.22); defaults are the thesis's (Sec. 7.1). K = [[k11, k12], [k12, k22]].
  double k11{0.5};
  double k12{0.0};
  double k22{0.5};
  double n{5.0};
  double delta{-0.02};
  double k_u{10.0};
  double k_r{10.0};
  MedusaParameters<double> model{};  ///< Table 3.2 by default
  // Input sets, in {B}:
  double d_hat{0.5};  ///< |R^T d_hat| <= d_hat (m/s)
  double d_hat_lateral{
      0.5};               ///< |(R^T d_hat)_y| <= d_hat_lateral (<= d_hat; = d_hat: the whole disk)
  double d_tilde{0.0};    ///< |R^T d_tilde| <= d_tilde (m/s)
  double d_hat_dot{0.0};  ///< |R^T d_hat_dot| <= d_hat_dot (m/s^2)
  // The set and the search.
  double level{1.0};        ///< c: the sublevel set {V <= c} (J)
  double level_outer{1.0};  ///< c_outer >= c: V_dot < 0 is proved on c <= V <= c_outer
  long max_boxes{3000000};  ///< branch-and-bound budget
};

/// @throws ParameterError for malformed inputs (non-finite values, n <= 0, delta >= 0, K not
/// symmetric-valid, non-positive inner gains, invalid model, negative input bounds,
/// d_hat_lateral > d_hat, level <= 0, level_outer < level, a non-positive budget). A hypothesis
/// that fails is not an error: it is a failed or inconclusive obligation of the certificate.
Certificate CertifyProp46(const Prop46Inputs& inputs);

/// The conclusions of a passed Prop. 4.6 certificate, typed (their keys in the file in quotes):
/// the bounds every state of the invariant set {V <= level} keeps.
struct Prop46Conclusions {
  Bounds e_prime;          ///< "bound.e_prime" (m)
  Bounds e;                ///< "bound.e" (m)
  Bounds u_tilde;          ///< "bound.u_tilde" (m/s)
  Bounds v;                ///< "bound.v" (m/s)
  Bounds r_tilde;          ///< "bound.r_tilde" (rad/s)
  Bounds nu_tilde;         ///< "bound.nu_tilde"
  Bounds invariant_level;  ///< "invariant_level"
};

/// The conclusions of `certificate` when it is a passed Prop. 4.6 certificate; nullopt
/// otherwise. @throws CertificateError naming a conclusion that a passed one lacks.
std::optional<Prop46Conclusions> Prop46ConclusionsOf(const Certificate& certificate);

/// Samples V_dot (double, worst admissible linear inputs) on level sets V = c for c on a
/// geometric grid and returns the smallest c of the grid at which no sample is >= 0, or 0 when
/// there is none. A heuristic starting point for CertifyProp46, not a proof; seeded, so
/// repeatable.
double SuggestProp46Level(const Prop46Inputs& inputs, double c_min = 1e-3, double c_max = 1e4,
                          int samples = 4000);

Prop46Inputs Prop46InputsFromCertificate(const Certificate& certificate, const std::string& source);
std::map<std::string, Bounds> ToInputMap(const Prop46Inputs& inputs);

}  // namespace shoal::proofs
