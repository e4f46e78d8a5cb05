#pragma once
/// @file
/// The closed loop of one vehicle on its mission, certified end to end (issue 15; statement,
/// method and obligations in proofs/closed-loop.md).
///
/// The loop is CalcPathFramePhysicalRates (core/control/closed_loop.h): the outer law (4.11), the
/// inner law (4.22) and the model (3.11)-(3.13), in the path-frame state
/// x = [e'_x, e'_y, u, v, phi, r] with phi = psi - chi, for a target at constant speed on a mission
/// of segments of constant curvature (lines and arcs). Its hypotheses are exogenous only: the
/// mission (speed, curvatures, segment durations), a bound on a constant current and on the
/// estimate error of d. No bound on u~, r~ or v is assumed: they are states here.
///
/// For each curvature of the mission (a "mode") the certificate holds a quadratic
/// V_m(x) = |U_m (x - x*_m)|^2 (U_m upper triangular, x*_m near the mode's equilibrium) and levels
/// c_0 < c_1 < ... < c_L with a rate gamma_j for each band, and proves by interval branch and
/// bound, on the core's own field with the second-order interval jet (proofs/interval/jet2.h),
///   V_m_dot + gamma_j V_m < 0  on the band c_j <= V_m <= c_(j+1).
/// So {V_m <= c_L} is forward invariant while the mode lasts, and a trajectory in it reaches
/// {V_m <= c_0} within the entry time sum_j ln(c_(j+1) / c_j) / gamma_j. For each switch from
/// segment k (mode m) to segment k+1 (mode n) it proves the dwell (the entry time is at most
/// segment k's duration) and the entry ({V_m <= c_0} lies in {V_n <= c_L}). By induction a
/// trajectory whose state is in its segment's set at the start of a segment stays in the sets
/// for the rest of the mission. The conclusions are sound bounds on |e'|, |e|, u, |v|, |phi| and
/// |r| on those sets.
///
/// Everything the search needs (centres, factors, levels, rates) is an input of the certificate,
/// chosen by a planner in double (checks/closed_loop/plan.h), so `shoal recheck` recomputes every
/// obligation from the file.

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/math/scalar.h"
#include "core/model/medusa_model.h"
#include "core/model/thrusters.h"
#include "proofs/certificate.h"

namespace shoal::proofs {

struct ClosedLoopMode {
  double curvature{0.0};                            ///< kappa (1/m), > 0 turns right
  Vector6<double> centre{Vector6<double>::Zero()};  ///< x*_m, [e'_x, e'_y, u, v, phi, r]
  /// U_m: upper triangular with a positive diagonal (the entries below it are ignored).
  Eigen::Matrix<double, 6, 6> factor{Eigen::Matrix<double, 6, 6>::Identity()};
  /// c_0 < ... < c_L (at least two): the inner level c_0, the invariant level c_L, the bands
  /// between.
  std::vector<double> levels{0.1, 1.0};
  std::vector<double> rates{0.01};  ///< gamma_j of band [c_j, c_(j+1)] (1/s), one per band
  [[nodiscard]] double level() const { return levels.back(); }
  [[nodiscard]] double level_inner() const { return levels.front(); }
};

struct ClosedLoopSegment {
  int mode{0};
  double duration{1.0};  ///< s: the segment's length over the speed
};

struct ClosedLoopInputs {
  OuterLoopGains<double> outer{};
  InnerLoopGains<double> inner{};
  MedusaParameters<double> model{};
  double speed{0.5};  ///< the target's speed along the path (m/s)
  /// Exogenous inputs (issue 15): |Vc| <= current (m/s), constant in {I}, any direction; and the
  /// estimate error |d - d_hat| <= d_tilde (m/s), constant in {I} (a leader's d source: exact
  /// gives 0, target-velocity |Vc|). Both enter the field as interval boxes.
  double current{0.0};
  double d_tilde{0.0};
  std::vector<ClosedLoopMode> modes;
  std::vector<ClosedLoopSegment> segments;  ///< in mission order
  long max_boxes{4000000};                  ///< budget of each band's branch and bound
  /// Threads for the bands (each band's search is independent). Execution only: not written to the
  /// file, and the certificate is the same bytes for any count.
  int threads{1};
  /// The sampled-data loop (issue 16, docs/sampled.md, proofs/sampled.md): (4.11) evaluated every
  /// `period` seconds and held (zero-order hold), (4.22) continuous on the held command. 0: the
  /// continuous loop (the closed-loop certificate); > 0: the sampled certificate, which also
  /// proves the two bounds below.
  double period{0.0};
  /// |d/dt u_d|, |d/dt r_d| (4.24) <= these on every used mode's set {V_m <= level[L]}
  /// (obligation hold.command_rate). Read only when period > 0.
  std::array<double, 2> command_rate_bound{};
  /// |x_dot_i| <= these on every used mode's set, for every held command within period *
  /// command_rate_bound of the command at the state (obligation hold.state_rate). Read only when
  /// period > 0.
  std::array<double, 6> state_rate_bound{};
  /// The thrusters between (4.22)'s tau and the plant (Sec. 3.5). Disabled (the default): the
  /// certificate models the unsaturated plant and says so. Enabled: obligation `thrusters` proves
  /// that both commanded forces stay inside their limits on every used mode's set (with the held
  /// offset when sampled), so the plant receives the commanded tau there.
  ThrusterConfig thrusters{};
};

/// @throws ParameterError for malformed inputs (invalid gains or model, a non-positive speed, no
/// mode or segment, a factor whose diagonal is not positive, levels that are not positive, finite
/// and increasing, rates that are not one positive rate per band, a segment with an unknown mode
/// or a non-positive duration, a budget outside [1, 1e9]). A hypothesis that fails is not an
/// error: it is a failed or inconclusive obligation.
Certificate CertifyClosedLoop(const ClosedLoopInputs& inputs);

/// The certificate's inputs as its file holds them, and back (recheck).
std::map<std::string, Bounds> ToInputMap(const ClosedLoopInputs& inputs);
/// @throws CertificateError naming the key for a missing, non-point or stray input. `threads` is
/// the hardware's (execution only).
ClosedLoopInputs ClosedLoopInputsFromCertificate(const Certificate& certificate,
                                                 const std::string& source);

/// The enclosures the sampled certificate's obligations hold.command_rate and hold.state_rate
/// compare with their bounds: max |d/dt [u_d, r_d]| and max |x_dot_i| over a box cover of every
/// used mode's set (the second with held offsets within period * command_rate_bound). The planner
/// sets the bounds from these.
struct ClosedLoopHoldRates {
  std::array<double, 2> command{};
  std::array<double, 6> state{};
  /// The commanded thruster forces [Fs, Fp] of (4.22)'s tau over the same cover (N), enclosed
  /// (lo, hi over both): computed whatever `thrusters.enabled` says.
  Bounds force{};
};
ClosedLoopHoldRates EncloseClosedLoopHoldRates(const ClosedLoopInputs& inputs);

/// The sampled certificate's enclosure of the hold offset [u_d, r_d](x_k) - [u_d, r_d](x(t)),
/// t_k <= t <= t_k + period, for every trajectory with x(t) in the box of y = [z_0 .. z_4, r] (mode
/// `mode`'s coordinates) that has stayed in the sets since t_k: for the tests.
std::array<Bounds, 2> ClosedLoopHoldOffsetEnclosure(const ClosedLoopInputs& inputs, int mode,
                                                    const std::array<Bounds, 6>& box);

/// V_m_dot at a physical state x, in double (the planner and the monitors): the formula the
/// certificate encloses.
double ClosedLoopLyapunovRate(const ClosedLoopInputs& inputs, int mode, const Vector6<double>& x);
/// V_m(x) = |U_m (x - x*_m)|^2 in double.
double ClosedLoopLyapunov(const ClosedLoopInputs& inputs, int mode, const Vector6<double>& x);

/// The band search's function g = V_m_dot + gamma V_m at a point y = [z_0 .. z_4, r] (double), and
/// the enclosure of g over a box of y that the search decides on (the box first cut to
/// |z|^2 <= level_hi): for the tests that hold the enclosure to the function.
/// With period > 0 the inner law tracks the command at the state plus `hold_offset` (the sampled
/// loop). `exogenous` = [c_x, c_y, d~_x, d~_y]: the current's path-frame components and the
/// estimate error's body-frame components, each within its bound (the enclosure holds every such
/// value).
double ClosedLoopBandFunction(const ClosedLoopInputs& inputs, int mode, double gamma,
                              const std::array<double, 6>& y,
                              const std::array<double, 2>& hold_offset = {},
                              const std::array<double, 4>& exogenous = {});
Bounds ClosedLoopBandEnclosure(const ClosedLoopInputs& inputs, int mode, double gamma,
                               double level_hi, const std::array<Bounds, 6>& box);

}  // namespace shoal::proofs
