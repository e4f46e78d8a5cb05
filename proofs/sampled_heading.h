#pragma once
/// @file
/// The sampled-data certificate of the controller flown at sea (issue 16, part 4;
/// proofs/sampled.md, "The heading/surge law"): the heading/surge law (6.2)-(6.5) with its PID
/// inner loop, both run every `period` seconds and their torques held, on the MEDUSA model
/// (3.11)-(3.13), following a target at constant speed on a mission of lines and arcs.
///
/// The loop is the map F from one sample instant to the next (core/control/heading_surge_sample.h,
/// the core's own law, PID and model on the interval jets), with the plant's flow over the period
/// enclosed by validated Picard steps (proofs/interval/picard_flow.h). The sample state is
/// xi = [e_x, e_y, phi, u, v, r, phi_d, I_psi, I_u]. For each curvature of the mission (a mode m)
/// the certificate holds a centre xi*_m, an upper-triangular U_m and a radius r_m; the set is
///   S_m(r) = { xi : |U_m (xi - xi*_m)| <= r }.
/// On S_m(r_m) it proves, with z = U_m (xi - xi*_m),
///   |z_(k+1)| <= a_m + sigma_m |z_k|,   a_m >= |U_m (F(xi*_m) - xi*_m)|,
///   sigma_m >= |U_m DF(xi) U_m^-1|_2 for every xi in S_m(r_m)   (the mean-value theorem),
/// and a_m + sigma_m r_m < r_m (obligation mode[m].contraction): S_m(rho) is then invariant for
/// every rho in [a_m / (1 - sigma_m), r_m], and |z_k| <= rho_inf + sigma_m^k (|z_0| - rho_inf),
/// rho_inf = a_m / (1 - sigma_m). A period that spans a switch of segments (the target on the old
/// curvature for some theta in [0, h], then on the new) is bounded the same way from the old
/// mode's set after the fewest steps the segment allows into the new mode's coordinates
/// (segment[k].entry). On every used set it also proves that the map is the smooth one the
/// bounds are taken of: the hold of Sec. 6.1.1 stays released (|V_d| > hold_enter), no heading
/// difference reaches the wrap at +-pi, and, with thrusters, both commanded forces stay within
/// their limits (so the plant receives the commanded tau; obligation mode[m].thrusters).
///
/// Everything the obligations need (centres, factors, radii) is an input, chosen in double by the
/// planner (checks/sampled/heading_plan.h), so `shoal recheck` recomputes each one from the file.

#include <array>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/control/heading_surge.h"
#include "core/control/heading_surge_sample.h"
#include "core/model/medusa_model.h"
#include "core/model/thrusters.h"
#include "proofs/certificate.h"

namespace shoal::proofs {

struct HeadingSampledMode {
  double curvature{0.0};  ///< kappa (1/m), > 0 turns right
  HeadingSampleState<double> centre{HeadingSampleState<double>::Zero()};  ///< xi*_m
  /// U_m: upper triangular with a positive diagonal (the entries below it are ignored).
  Eigen::Matrix<double, 9, 9> factor{Eigen::Matrix<double, 9, 9>::Identity()};
  double radius{0.1};  ///< r_m, in the norm |U_m (xi - xi*_m)|
};

struct HeadingSampledSegment {
  int mode{0};
  double duration{1.0};  ///< s: the segment's length over the speed
};

struct HeadingSampledInputs {
  HeadingSurgeGains<double> law{};
  HeadingPidGains<double> pid{};
  MedusaParameters<double> model{};
  ThrusterConfig thrusters{};
  double speed{0.3};   ///< the target's speed (m/s)
  double period{0.2};  ///< h: the law and the PID run every h seconds (s)
  std::vector<HeadingSampledMode> modes;
  std::vector<HeadingSampledSegment> segments;  ///< in mission order
  int substeps{128};                            ///< Picard substeps of the flow over one period
  /// k: the contraction is proved for G = F^k, k periods at a time. 1 by measurement: F^k for
  /// k > 1 would contract more, but its enclosure over the set loses to the wrapping effect of
  /// boxes through k periods (proofs/sampled.md).
  int steps{1};
};

/// @throws ParameterError for malformed inputs (invalid gains, model or thrusters, a speed or
/// period that is not positive, no mode or segment, a factor whose diagonal is not positive, a
/// radius that is not positive, a segment with an unknown mode or a non-positive duration,
/// substeps outside [1, 100000]). A hypothesis that fails is not an error: it is a failed or
/// inconclusive obligation.
Certificate CertifySampledHeadingSurge(const HeadingSampledInputs& inputs);

/// The certificate's inputs as its file holds them, and back (recheck).
std::map<std::string, Bounds> ToInputMap(const HeadingSampledInputs& inputs);
/// @throws CertificateError naming the key for a missing, non-point or stray input.
HeadingSampledInputs HeadingSampledInputsFromCertificate(const Certificate& certificate,
                                                         const std::string& source);

/// What the obligations enclose for `plain` periods from S_from(radius) on from's curvature, then,
/// if `across_switch`, one period across the switch into to's (theta in [0, h] on the old
/// curvature), read in the coordinates of mode `to`. The side conditions (speed_min, force, e_norm,
/// tube) are over every period of the run.
struct HeadingStepBound {
  bool flow_ok{false};      ///< every Picard substep found its a priori box
  double offset{INFINITY};  ///< >= |U_to (G(xi*_from) - xi*_to)|, G the run's map
  double offset_lo{0.0};    ///< <= the same: a certified lower bound, at a point of the set
  double gain{INFINITY};    ///< >= |U_to DG(xi) U_from^-1|_2 over S_from(radius)
  double speed_min{0.0};    ///< <= |V_d| (6.2) over the set
  Bounds force{};           ///< encloses both commanded thruster forces over the set (N)
  Bounds e_norm{};          ///< encloses |e(t)| for t in the period, from the set (m)
  std::array<Bounds, 6>
      tube{};  ///< [p, psi, nu] over each period, in the target's frame at its start
};
/// @throws ParameterError for inputs CertifySampledHeadingSurge refuses, a mode index out of range,
/// a radius that is negative or not finite, or `plain` outside [0, 1000].
HeadingStepBound BoundHeadingSteps(const HeadingSampledInputs& inputs, int from, double radius,
                                   int to, int plain, bool across_switch);

/// The sample map F in double, the plant integrated by RK4 in `rk4_substeps` steps per period,
/// the target on curvature `curvature`, the thrusters applied (ThrusterTau) as the simulation
/// does: the planner's and the tests' map (a state that is not finite maps to one that is not).
/// @throws ParameterError for a period that is not positive, a curvature that is not finite, or
/// rk4_substeps outside [1, 100000].
HeadingSampleState<double> HeadingSampleMap(const HeadingSampledInputs& inputs,
                                            const HeadingSampleState<double>& xi, double curvature,
                                            int rk4_substeps);

}  // namespace shoal::proofs
