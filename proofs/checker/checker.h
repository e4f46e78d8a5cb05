#pragma once
/// @file
/// Independent checkers of Prop. 4.2 certificates (issue 15, part 4; proofs/prop42.md), of
/// observer certificates (5.27) (CheckObserverCertificate below; proofs/observer.md), of
/// Prop. 4.6 certificates (CheckProp46Certificate below; proofs/prop46.md) and of the continuous
/// closed loop's (CheckClosedLoopCertificate below; proofs/closed-loop.md).
///
/// It shares nothing with the certifier (proofs/prop42.cc, proofs/interval/) but the file: it
/// reads the certificate's JSON with its own code, evaluates with another interval library
/// (MPFI, on MPFR with directed rounding), and writes the obligations from the thesis's
/// statements (EQUATIONS.md, Prop. 4.2) rather than calling the core's control law:
/// - K positive definite: lambda_min(K) = (k11 + k22)/2 - sqrt(((k11 - k22)/2)^2 + k12^2) > 0
///   over the gain box;
/// - the input restriction (4.16): W < theta lambda_min(K), W = bound.w if given, else
///   max(1, |delta|) u_tilde + v + d_tilde;
/// - the decrease radius (4.17) rho = n artanh(W / (theta lambda_min(K))) against the file's;
/// - the branch and bound's leaf cover: the leaves cover the claimed region (the annulus
///   r_in <= |e'| <= outer_radius, every angle phi of e' in [0, 2 pi], the gain box), and on
///   every leaf f < 0 with
///     f(e') = -e'^T K tanh(e'/n) + |e'| W + (1 - theta) e'^T K e' tanh(|e'|/n) / |e'|,
///   the slack of V_dot <= -(1 - theta) e'^T K e' tanh(|e'|/n)/|e'| for every |w| <= W under
///   (4.11) (V_dot = e'^T (Gamma u_bar_d + w), Gamma u_bar_d = -K tanh(e'/n) in {B} with the
///   feedforward in w). With the vector saturation (4.9) and e' = r [cos phi, sin phi] it is
///   f = r (W - theta q(phi) tanh(r/n)), q = k11 cos^2 + 2 k12 cos sin + k22 sin^2. Each leaf's
///   enclosure in the file must meet the checker's own;
/// - the conclusions follow: ultimate_bound_e_prime >= r_in (the cover's inner radius) and
///   ultimate_bound_e >= r_in + max |delta|.
/// A leaf that the checker's enclosure (naive and mean-value form, intersected) cannot decide is
/// bisected, up to a budget; past it the leaf fails.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace shoal::checker {

struct CheckResult {
  bool ok{false};
  std::vector<std::string> failures;  ///< each names the field, the leaf or the uncovered box
  long leaves{0};                     ///< leaves of the file's cover
  long evaluations{0};                ///< enclosures of f computed (sub-boxes included)
  long subdivided{0};                 ///< leaves that needed bisection
  double seconds{0.0};
  std::string method;  ///< "MPFI 1.5.3 (MPFR 4.2.0), 80-bit endpoints, ..."
};

/// Checks the text of a Prop. 4.2 certificate file independently, as described above. A file
/// that is not a passed Prop. 4.2 certificate with a cover is a failure that says so (not an
/// exception); so is any malformed field.
CheckResult CheckProp42Certificate(const std::string& json_text);

/// Checks the text of an observer certificate (proposition "5.27", proofs/observer.md)
/// independently of the certifier (proofs/observer_cert.cc, FLINT and Arb): with its own exact
/// linear algebra on GMP's rationals (the inputs are doubles), MPFI for the square roots, and the
/// matrices of (5.20) (upper segment) or (5.43) (lower) written from the thesis, it
/// - solves (5.24), L^T P + P L + Q = 0 with L = A - Ko C, exactly and checks that the file's P
///   contains the solution;
/// - proves Q > 0 and P > 0 by an exact LDL^T, so L is Hurwitz (Lyapunov's theorem) and the
///   solution unique;
/// - proves both sides of the file's lambda_min(Q), lambda_min(P), lambda_max(P) and
///   max Re eig(L) enclosures (shifted matrices semidefinite or not; L shifted Hurwitz or not),
///   sharpened by bisection;
/// - encloses |b| (|v|, or sqrt(v^2 + pd_ddot^2) for the lower segment), the decrease radius
///   (5.27) 2 lambda_max(P) |b| / (theta lambda_min(Q)), the invariant level lambda_max(P) r^2 and
///   the ultimate bound r sqrt(lambda_max(P) / lambda_min(P)) from its own bounds and checks that
///   each lies within the file's enclosure.
/// The file's eig_L[i] and pole_distance are not checked here (recheck recomputes them). It checks
/// passed certificates only; a failed or malformed file is a failure that says so.
CheckResult CheckObserverCertificate(const std::string& json_text);

/// Checks the text of a Prop. 4.6 certificate (proposition "4.6", proofs/prop46.md) independently
/// of the certifier (proofs/prop46.cc, which evaluates the core's CalcClosedLoopRates on the
/// project's interval type): V_dot of (4.29) is written here from the thesis's (3.13), (4.7),
/// (4.9), (4.11), (4.22) and the command rate d/dt [u_d, r_d] along the flow, on MPFI, with the
/// worst case over the linear inputs (|R^T d_tilde| <= bound.d_tilde, |R^T d_hat_dot| <=
/// bound.d_hat_dot) taken exactly through the gradients' norms.
/// - passed: its own branch and bound over the shell level <= V <= level_outer (the faces of the
///   cube projected onto the sphere of z = [e', sqrt(M) nu_tilde], times the box of R^T d_hat cut
///   to its disk) proves V_dot < 0 on every box, within `max_boxes` enclosures; past them, or on a
///   box where V_dot >= 0, the file is rejected. Its conclusions must hold: |e'| <= sqrt(2c),
///   |e| <= sqrt(2c) + |delta|, |u~|, |v|, |r~| <= sqrt(2c / M_ii), |nu~| <= sqrt(2c / min M_ii)
///   and invariant_level = [c, c], on 128-bit enclosures.
/// - failed: the certified point of the obligation's detail is admissible (y on a face, rho in the
///   shell, R^T d_hat in its disk) and the worst V_dot there is >= 0, on the exact level set
///   (rho = sqrt(2 level) enclosed) when the shell is one level.
/// An inconclusive file claims nothing: a failure that says so; so is any malformed field.
CheckResult CheckProp46Certificate(const std::string& json_text, long max_boxes = 20000000);

/// Checks the text of a passed continuous closed-loop certificate (proposition "closed-loop",
/// proofs/closed-loop.md) independently of the certifier (proofs/closed_loop.cc, which evaluates
/// the core's CalcPathFramePhysicalRates on second-order interval jets): the path-frame field of
/// (3.13), (4.7), (4.9), (4.11), (4.22) with phi_dot = r - kappa V is written here from the
/// thesis on MPFI, and g = V_dot + rate V with V = |U (x - centre)|^2 is enclosed on second-order
/// jets of its own (value, gradient and Hessian over the box): the least of the naive, centred,
/// second-order and concave forms (the last with a Q proved negative definite by an interval
/// Cholesky), on each branch of the drag's |u|, |v| where they straddle 0 and on each side of
/// r = 0; G'' of the vector tanh (4.9) by a Cauchy bound on its series (closed_loop_checker.cc).
/// - every band: the file's split tree (`split_trees`, SplitTree in proofs/certificate.h) is
///   replayed from its root, which must hold the band's bounding box; every box the tree ends a
///   path with is shown outside the band or g < 0 on its points in the band, bisected by the
///   checker to a depth of 10 (the cut at r = 0 aside); a point of the band with g >= 0, a box
///   still undecided, codes that end early or are left over each reject the file;
/// - every switch: the dwell (sum_j ln(level[j+1]/level[j]) / rate[j] <= the duration, MPFI's
///   log) and the entry (|U_n U_m^-1|_2 sqrt(level[0]_m) + |U_n (centre_m - centre_n)| <=
///   sqrt(level[L]_n), the spectral norm bounded by an interval Cholesky of t^2 I - A^T A);
/// - the conclusions that follow from the sets' shapes: each used mode's bound.e_prime, bound.e,
///   their inner-set versions and entry_time, and the union's bound.e_prime, bound.e, range.u,
///   bound.v, bound.phi and bound.r (a bound's lower end must be 0 or below).
/// Not checked here (recheck recomputes them with the certifier's code): bound.u_tilde,
/// bound.r_tilde, bound.thruster_force and the thrusters' obligation. A sampled certificate, or one
/// that is not passed, is a failure that says so; so is any malformed field. The bands run on
/// `threads` threads.
CheckResult CheckClosedLoopCertificate(const std::string& json_text, int threads = 1);

/// For the tests: the checker's own enclosure of a band's function g = V_dot + rate V of mode
/// `mode` of a closed-loop file at the point y = [z_0 .. z_4, r] (point_lo, point_hi), and its
/// upper bound over the box y +- half_width (box_upper; NaN when the box straddles r = 0, which
/// the checker splits first). All NaN when the file's statement cannot be read.
struct ClosedLoopProbe {
  double point_lo, point_hi, box_upper;
};
ClosedLoopProbe ProbeClosedLoopBand(const std::string& json_text, std::size_t mode, double rate,
                                    const std::array<double, 6>& y, double half_width);

/// "MPFI x.y.z (MPFR a.b.c)".
std::string CheckerLibraryVersion();

}  // namespace shoal::checker
