#include "proofs/sampled_heading.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/sim/rk4.h"
#include "proofs/interval/interval.h"
#include "proofs/interval/jet.h"
#include "proofs/interval/matrix_bounds.h"
#include "proofs/interval/picard_flow.h"
#include "proofs/obligation_helpers.h"

namespace shoal::proofs {

namespace {

using I = Interval;
using internal::ToBounds;
constexpr std::size_t kDims = 9;
using J = Jet<static_cast<int>(kDims)>;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
constexpr int kMaxSubsteps = 100000;
constexpr int kMaxSteps = 1000;

using internal::ModeKey;
using internal::SegmentKey;

void Validate(const HeadingSampledInputs& in) {
  ValidateHeadingSurgeGains(in.law, "heading");
  ValidateHeadingPidGains(in.pid, "pid");
  ValidateMedusaParameters(in.model);
  ValidateThrusterConfig(in.thrusters, "thrusters");
  RequirePositive("sampled_heading.speed", in.speed);
  RequirePositive("sampled_heading.period", in.period);
  if (in.substeps < 1 || in.substeps > kMaxSubsteps) {
    ThrowParameterError("sampled_heading.substeps", std::to_string(in.substeps),
                        "must be in [1, 100000]");
  }
  if (in.steps < 1 || in.steps > kMaxSteps) {
    ThrowParameterError("sampled_heading.steps", std::to_string(in.steps), "must be in [1, 1000]");
  }
  if (in.modes.empty())
    ThrowParameterError("sampled_heading.modes", "none", "must hold at least one mode");
  if (in.segments.empty())
    ThrowParameterError("sampled_heading.segments", "none", "must hold at least one segment");
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    const HeadingSampledMode& mode = in.modes[m];
    RequireFinite("sampled_heading." + ModeKey(m, "curvature"), mode.curvature);
    RequirePositive("sampled_heading." + ModeKey(m, "radius"), mode.radius);
    for (int i = 0; i < 9; ++i) {
      RequireFinite("sampled_heading." + ModeKey(m, "centre[" + std::to_string(i) + "]"),
                    mode.centre(i));
      RequirePositive("sampled_heading." +
                          ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(i) + "]"),
                      mode.factor(i, i));
      for (int j = i + 1; j < 9; ++j) {
        RequireFinite("sampled_heading." +
                          ModeKey(m, "U[" + std::to_string(i) + "][" + std::to_string(j) + "]"),
                      mode.factor(i, j));
      }
    }
  }
  for (std::size_t k = 0; k < in.segments.size(); ++k) {
    const HeadingSampledSegment& s = in.segments[k];
    if (s.mode < 0 || static_cast<std::size_t>(s.mode) >= in.modes.size()) {
      ThrowParameterError("sampled_heading." + SegmentKey(k, "mode"), std::to_string(s.mode),
                          "must name one of the " + std::to_string(in.modes.size()) + " modes");
    }
    RequirePositive("sampled_heading." + SegmentKey(k, "duration"), s.duration);
    if (!(s.duration >= in.period)) {
      ThrowParameterError("sampled_heading." + SegmentKey(k, "duration"), FormatValue(s.duration),
                          "must be at least the period (" + FormatValue(in.period) +
                              " s): a period may hold at most one switch");
    }
  }
}

// The law, the PID and the model on the scalar T.
template <typename T>
struct Laws {
  HeadingSurgeController<T> law;
  HeadingPidController<T> pid;
};

template <typename T>
Laws<T> MakeLaws(const HeadingSampledInputs& in) {
  HeadingSurgeGains<T> g;
  for (int i = 0; i < 4; ++i) g.K(i) = T(in.law.K(i));
  g.n = T(in.law.n);
  g.hold_enter = T(in.law.hold_enter);
  g.hold_exit = T(in.law.hold_exit);
  g.max_heading_rate = T(in.law.max_heading_rate);
  HeadingPidGains<T> p;
  p.kp_psi = T(in.pid.kp_psi);
  p.ki_psi = T(in.pid.ki_psi);
  p.kd_psi = T(in.pid.kd_psi);
  p.kp_u = T(in.pid.kp_u);
  p.ki_u = T(in.pid.ki_u);
  p.integral_limit = T(in.pid.integral_limit);
  return {HeadingSurgeController<T>(g), HeadingPidController<T>(in.model.template cast<T>(), p)};
}

// The plant (3.11)-(3.13) under a held tau, no current, on whatever scalar the integrator asks
// (the flow's scalar, or Jet<6> for its second-order step).
template <typename S>
auto HeldPlant(const MedusaParameters<double>& model, const Vector2<S>& tau) {
  return [&model, tau](const auto& x) {
    using X = typename std::decay_t<decltype(x)>::Scalar;
    const MedusaParameters<X> m = model.template cast<X>();
    const Vector2<X> t(X(tau(0)), X(tau(1)));
    return CalcStateDerivative<X>(m, x, t, Vector2<X>(X(0.0), X(0.0)));
  };
}

// The target's motion over one period: on `from`'s curvature, or across a switch (theta in [0, h]
// on `from`'s, the rest on `to`'s).
template <typename T>
TargetStep<T> StepOver(const HeadingSampledInputs& in, int from, int to, bool across_switch) {
  const T speed(in.speed);
  const T h(in.period);
  const double k_from = in.modes[static_cast<std::size_t>(from)].curvature;
  if (!across_switch) return CalcTargetStep<T>(speed, k_from, h);
  const T theta(I(0.0, in.period));
  const double k_to = in.modes[static_cast<std::size_t>(to)].curvature;
  return ComposeTargetSteps(CalcTargetStep<T>(speed, k_from, theta),
                            CalcTargetStep<T>(speed, k_to, T(h - theta)));
}

// max |xi_i - centre_i| over S(radius): |row_i(U^-1)| radius.
std::array<I, kDims> HalfExtents(const IntervalMatrix<kDims>& inv, double radius) {
  std::array<I, kDims> out;
  for (std::size_t i = 0; i < kDims; ++i) out[i] = Norm(inv[i]) * I(radius);
  return out;
}

void Push(Certificate* cert, const std::string& name, const std::string& statement,
          const I& enclosure, const I& margin, const std::string& detail = "") {
  cert->obligations.push_back(
      {name, statement, ToBounds(enclosure), ToBounds(margin), internal::Decide(margin), detail});
}

}  // namespace

HeadingStepBound BoundHeadingSteps(const HeadingSampledInputs& in, int from, double radius, int to,
                                   int plain, bool across_switch) {
  Validate(in);
  const auto mode_index = [&](const char* name, int m) {
    if (m < 0 || static_cast<std::size_t>(m) >= in.modes.size()) {
      ThrowParameterError(std::string("sampled_heading.") + name, std::to_string(m),
                          "must name one of the " + std::to_string(in.modes.size()) + " modes");
    }
  };
  mode_index("from", from);
  mode_index("to", to);
  if (!(std::isfinite(radius) && radius >= 0.0))
    ThrowParameterError("sampled_heading.radius", FormatValue(radius), "must be finite and >= 0");
  if (plain < 0 || plain > kMaxSteps)
    ThrowParameterError("sampled_heading.plain", std::to_string(plain), "must be in [0, 1000]");
  const HeadingSampledMode& a = in.modes[static_cast<std::size_t>(from)];
  const HeadingSampledMode& b = in.modes[static_cast<std::size_t>(to)];
  HeadingStepBound out;
  const int periods = plain + (across_switch ? 1 : 0);
  if (periods < 1) return out;
  const IntervalMatrix<kDims> inv = InverseUpperTriangular<kDims>(a.factor);
  const std::array<I, kDims> half = HalfExtents(inv, radius);
  // The target's motion in period j: the old curvature, the last one across the switch.
  const auto step = [&](auto scalar, int j) {
    using T = decltype(scalar);
    const bool switching = across_switch && j == periods - 1;
    return StepOver<T>(in, from, switching ? to : from, switching);
  };
  // z = U_to (xi - centre_to) of the last state.
  const auto to_z = [&](const auto& xi) {
    using T = typename std::decay_t<decltype(xi)>::Scalar;
    std::array<T, kDims> z{};
    for (std::size_t i = 0; i < kDims; ++i) {
      z[i] = T(0.0);
      for (std::size_t j = i; j < kDims; ++j) {
        z[i] += T(b.factor(static_cast<int>(i), static_cast<int>(j))) *
                T(xi(static_cast<int>(j)) - T(b.centre(static_cast<int>(j))));
      }
    }
    return z;
  };

  // The offset: the periods from the centre. The law and the PID run on a one-variable jet (its
  // wrap flags a jump, as over the set), the flow on the interval scalar (second-order); the
  // centre's own |V_d| joins speed_min, so its hold decision is checked too.
  double centre_speed = INFINITY;
  {
    using J1 = Jet<1>;
    const Laws<J1> laws = MakeLaws<J1>(in);
    const Vector2<J1> d_hat(J1(in.speed), J1(0.0));
    HeadingSampleState<I> xi;
    for (int i = 0; i < 9; ++i) xi(i) = I(a.centre(i));
    for (int j = 0; j < periods; ++j) {
      HeadingSampleState<J1> xj;
      for (int i = 0; i < 9; ++i) xj(i) = J1(xi(i));
      const HeldHeadingCommand<J1> c1 =
          CalcHeldHeadingCommand(laws.law, laws.pid, xj, d_hat, J1(in.period));
      if (!isfinite(c1.tau(0)) || !isfinite(c1.tau(1)) || !isfinite(c1.phi_d))
        return out;  // a wrap's jump
      centre_speed = std::fmin(centre_speed, sqrt(sqr(c1.V_d(0).v) + sqr(c1.V_d(1).v)).lo());
      HeldHeadingCommand<I> cmd;
      cmd.tau = Vector2<I>(c1.tau(0).v, c1.tau(1).v);
      cmd.V_d = Vector2<I>(c1.V_d(0).v, c1.V_d(1).v);
      cmd.u_d = c1.u_d.v;
      cmd.phi_d = c1.phi_d.v;
      cmd.integral_psi = c1.integral_psi.v;
      cmd.integral_u = c1.integral_u.v;
      const FlowEnclosure<I, 6> flow = EnclosePicardFlow<6>(
          HeldPlant(in.model, cmd.tau), HeadingSampleToVehicle(xi), in.period, in.substeps);
      if (!flow.ok) return out;
      xi = HeadingSampleFromVehicle(flow.end, cmd, step(I(0.0), j));
    }
    const I norm = Norm(to_z(xi));
    out.offset = norm.hi();
    out.offset_lo = norm.lo();
  }

  // The gain: D(F^periods) over the set, on jets in z = U_from (xi - centre_from): xi_i over the
  // set's box with d xi_i / d z_j = (U_from^-1)_ij. Every period's controller and tube are
  // evaluated over the image of the set, so the side conditions hold at every sample on the way.
  const Laws<J> laws = MakeLaws<J>(in);
  const Vector2<J> d_hat(J(in.speed), J(0.0));
  HeadingSampleState<J> xi;
  for (std::size_t i = 0; i < kDims; ++i) {
    J x(I(a.centre(static_cast<int>(i))) + I(-half[i].hi(), half[i].hi()));
    for (std::size_t j = 0; j < kDims; ++j) x.d[j] = inv[i][j];
    xi(static_cast<int>(i)) = x;
  }
  out.speed_min = centre_speed;
  I force = I::Entire();
  I e_norm = I::Entire();
  std::array<I, 6> tube;
  for (int j = 0; j < periods; ++j) {
    const HeldHeadingCommand<J> cmd =
        CalcHeldHeadingCommand(laws.law, laws.pid, xi, d_hat, J(in.period));
    out.speed_min = std::fmin(out.speed_min, sqrt(sqr(cmd.V_d(0).v) + sqr(cmd.V_d(1).v)).lo());
    const Vector2<J> forces = CalcThrusterForces(cmd.tau, in.thrusters.arm);
    const I period_force = I::Hull(forces(0).v, forces(1).v);
    force = j == 0 ? period_force : I::Hull(force, period_force);
    // |e(t)| = |p(t) - pd(t)| between samples, substep by substep: pd over the substep's times
    // from the target's motion; across a switch, from the old curvature's, widened by the most a
    // change of curvature dk can move the target in a period, |dk| V^2 h^2 / 2.
    const bool switching = across_switch && j == periods - 1;
    const double dk = switching ? std::fabs(a.curvature - b.curvature) : 0.0;
    const I drift = I(dk) * sqr(I(in.speed)) * sqr(I(in.period)) * 0.5;
    I period_e(0.0);
    const auto observe = [&](int k, const I& times, const Eigen::Matrix<J, 6, 1>& c) {
      const Vector2<I> pd = CalcTargetStep<I>(I(in.speed), a.curvature, times).displacement;
      const I dx = c(0).v - pd(0) + I(-drift.hi(), drift.hi());
      const I dy = c(1).v - pd(1) + I(-drift.hi(), drift.hi());
      const I substep_e = sqrt(sqr(dx) + sqr(dy));
      period_e = k == 0 ? substep_e : I::Hull(period_e, substep_e);
    };
    const FlowEnclosure<J, 6> flow = EnclosePicardFlow<6>(
        HeldPlant(in.model, cmd.tau), HeadingSampleToVehicle(xi), in.period, in.substeps, observe);
    if (!flow.ok) return out;
    for (std::size_t i = 0; i < 6; ++i) {
      const I t = flow.tube(static_cast<int>(i)).v;
      tube[i] = j == 0 ? t : I::Hull(tube[i], t);
    }
    e_norm = j == 0 ? period_e : I::Hull(e_norm, period_e);
    xi = HeadingSampleFromVehicle(flow.end, cmd, step(J(0.0), j));
  }
  out.force = ToBounds(force);
  out.e_norm = ToBounds(e_norm);
  for (std::size_t i = 0; i < 6; ++i) out.tube[i] = ToBounds(tube[i]);
  const std::array<J, kDims> z = to_z(xi);
  IntervalMatrix<kDims> M{};
  for (std::size_t i = 0; i < kDims; ++i) {
    for (std::size_t j = 0; j < kDims; ++j) M[i][j] = z[i].d[j];
  }
  out.gain = TightSpectralNormBound(M);
  out.flow_ok = std::isfinite(out.gain) && std::isfinite(out.offset);
  return out;
}

HeadingSampleState<double> HeadingSampleMap(const HeadingSampledInputs& in,
                                            const HeadingSampleState<double>& xi, double curvature,
                                            int rk4_substeps) {
  // Cheap checks only: the planner iterates this map thousands of times (Validate's messages are
  // built per field), and a state that is not finite gives a state that is not finite.
  RequirePositive("sampled_heading.period", in.period);
  RequireFinite("sampled_heading.curvature", curvature);
  if (rk4_substeps < 1 || rk4_substeps > kMaxSubsteps) {
    ThrowParameterError("sampled_heading.rk4_substeps", std::to_string(rk4_substeps),
                        "must be in [1, 100000]");
  }
  const Laws<double> laws = MakeLaws<double>(in);
  const double h = in.period;
  const double dt = h / rk4_substeps;
  const auto flow = [&](const VehicleState<double>& x0, const Vector2<double>& tau) {
    const Vector2<double> applied = ThrusterTau(in.thrusters, tau);
    VehicleState<double> x = x0;
    for (int k = 0; k < rk4_substeps; ++k) {
      x = Rk4Step(
          [&](double, const VehicleState<double>& s) {
            return CalcStateDerivative(in.model, s, applied, Vector2<double>(0.0, 0.0));
          },
          k * dt, x, dt);
    }
    return x;
  };
  return CalcHeadingSampleMap(laws.law, laws.pid, xi, Vector2<double>(in.speed, 0.0), h,
                              CalcTargetStep<double>(in.speed, curvature, h), flow);
}

std::map<std::string, Bounds> ToInputMap(const HeadingSampledInputs& in) {
  auto point = [](double x) { return Bounds{x, x}; };
  std::map<std::string, Bounds> out = {
      {"heading.K.k11", point(in.law.K(0, 0))},
      {"heading.K.k12", point(in.law.K(0, 1))},
      {"heading.K.k22", point(in.law.K(1, 1))},
      {"heading.n", point(in.law.n)},
      {"heading.hold_enter", point(in.law.hold_enter)},
      {"heading.hold_exit", point(in.law.hold_exit)},
      {"heading.max_heading_rate", point(in.law.max_heading_rate)},
      {"pid.kp_psi", point(in.pid.kp_psi)},
      {"pid.ki_psi", point(in.pid.ki_psi)},
      {"pid.kd_psi", point(in.pid.kd_psi)},
      {"pid.kp_u", point(in.pid.kp_u)},
      {"pid.ki_u", point(in.pid.ki_u)},
      {"pid.integral_limit", point(in.pid.integral_limit)},
      {"thrusters.enabled", point(in.thrusters.enabled ? 1.0 : 0.0)},
      {"thrusters.arm", point(in.thrusters.arm)},
      {"thrusters.max_forward", point(in.thrusters.max_forward)},
      {"thrusters.max_reverse", point(in.thrusters.max_reverse)},
      {"speed", point(in.speed)},
      {"period", point(in.period)},
      {"bound.current", point(0.0)},
      {"flow.substeps", point(static_cast<double>(in.substeps))},
      {"map.steps", point(static_cast<double>(in.steps))}};
  internal::AddModelInputs(in.model, &out);
  for (std::size_t k = 0; k < in.modes.size(); ++k) {
    const HeadingSampledMode& mode = in.modes[k];
    out[ModeKey(k, "curvature")] = point(mode.curvature);
    out[ModeKey(k, "radius")] = point(mode.radius);
    internal::AddModeShape(k, mode.centre, mode.factor, &out);
  }
  internal::AddSegments(in.segments, &out);
  return out;
}

HeadingSampledInputs HeadingSampledInputsFromCertificate(const Certificate& c,
                                                         const std::string& source) {
  const internal::InputReader reader(c, source);
  const auto get = [&](const std::string& key) { return reader.Point(key); };
  const auto integer = [&](const std::string& key, double lo, double hi) {
    return reader.Integer(key, lo, hi);
  };
  HeadingSampledInputs in;
  in.law.K << get("heading.K.k11"), get("heading.K.k12"), get("heading.K.k12"),
      get("heading.K.k22");
  in.law.n = get("heading.n");
  in.law.hold_enter = get("heading.hold_enter");
  in.law.hold_exit = get("heading.hold_exit");
  in.law.max_heading_rate = get("heading.max_heading_rate");
  in.pid.kp_psi = get("pid.kp_psi");
  in.pid.ki_psi = get("pid.ki_psi");
  in.pid.kd_psi = get("pid.kd_psi");
  in.pid.kp_u = get("pid.kp_u");
  in.pid.ki_u = get("pid.ki_u");
  in.pid.integral_limit = get("pid.integral_limit");
  in.thrusters.enabled = integer("thrusters.enabled", 0.0, 1.0) == 1;
  in.thrusters.arm = get("thrusters.arm");
  in.thrusters.max_forward = get("thrusters.max_forward");
  in.thrusters.max_reverse = get("thrusters.max_reverse");
  in.model = internal::ReadModelInputs(get);
  in.speed = get("speed");
  in.period = get("period");
  if (get("bound.current") != 0.0) {
    throw CertificateError(source + ": inputs.bound.current: " + FormatValue(get("bound.current")) +
                           " must be 0 (the heading/surge certificate covers no current so far)");
  }
  in.substeps = static_cast<int>(integer("flow.substeps", 1.0, kMaxSubsteps));
  in.steps = static_cast<int>(integer("map.steps", 1.0, kMaxSteps));
  for (std::size_t k = 0; c.inputs.count(ModeKey(k, "curvature")) != 0; ++k) {
    HeadingSampledMode mode;
    mode.curvature = get(ModeKey(k, "curvature"));
    mode.radius = get(ModeKey(k, "radius"));
    internal::ReadModeShape(reader, k, &mode.centre, &mode.factor);
    in.modes.push_back(mode);
  }
  in.segments = internal::ReadSegments<HeadingSampledSegment>(reader, in.modes.size());
  reader.RequireAllRead(ToInputMap(in).size());
  return in;
}

Certificate CertifySampledHeadingSurge(const HeadingSampledInputs& in) {
  RequireRoundToNearest("sampled_heading");
  const auto start = std::chrono::steady_clock::now();
  Validate(in);
  Certificate cert;
  cert.proposition = Proposition::kSampledHeading;
  cert.title =
      "The heading/surge law (6.2)-(6.5) with its PID, sampled and held every `period` s, on its "
      "mission "
      "((3.11)-(3.13)): certified invariant sets of the sample map per segment, with the entry at "
      "each switch";
  cert.inputs = ToInputMap(in);
  cert.assumptions = {
      std::string(
          "vehicle model (3.11)-(3.13) with the given coefficients; the heading/surge law "
          "(6.2)-(6.5) and the "
          "PID (HeadingPidController) evaluated at the sample instants t_k = k period from the "
          "exact state "
          "there (no navigation filter or sensor noise), their torques held (zero-order hold) ") +
          (in.thrusters.enabled ? "through the thrusters, proved unsaturated on the sets "
                                  "(obligations mode[m].thrusters)"
                                : "without actuator saturation"),
      std::string(
          "the law and the PID are past their first sample (initialized: psi_d and the PID's "
          "memory are "
          "states of xi); the hold may be in either state (obligations no_hold release it)"),
      std::string(
          "the target moves at `speed` along the segments in order, each of constant curvature "
          "mode[segment.mode].curvature for segment.duration seconds; its course is continuous at "
          "the switches"),
      std::string("no current (bound.current = 0), so the law's feedforward d_hat is the target's "
                  "velocity"),
      std::string("the sample state xi = [e_x, e_y, phi, u, v, r, phi_d, I_psi, I_u] "
                  "(core/control/heading_surge_sample.h); "
                  "S_m(r) = {|U_m (xi - centre_m)| <= r} with U_m = mode[m].U (upper triangular)"),
      std::string("the plant's flow over each period is enclosed by validated Picard steps "
                  "(flow.substeps per period)")};
  cert.provenance["bound.current"] = {Source::kExogenous,
                                      "0: no current, an input of the certificate"};

  std::vector<bool> used(in.modes.size(), false);
  for (const HeadingSampledSegment& s : in.segments) used[static_cast<std::size_t>(s.mode)] = true;
  std::vector<I> rho_inf(in.modes.size(), I(0.0));
  std::vector<I> sigma(in.modes.size(), I(1.0));
  std::vector<HeadingStepBound> bounds(in.modes.size());
  std::vector<I> e_switch;
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    if (!used[m]) continue;
    const HeadingSampledMode& mode = in.modes[m];
    const HeadingStepBound b = BoundHeadingSteps(in, static_cast<int>(m), mode.radius,
                                                 static_cast<int>(m), in.steps, false);
    bounds[m] = b;
    const std::string flow_detail =
        b.flow_ok ? ""
                  : "the validated flow found no a priori enclosure, or an enclosure is not finite";
    Push(&cert, ModeKey(m, "no_hold"),
         "|V_d| (6.2) > heading.hold_exit at every period of G from S_m(radius): the psi_d hold of "
         "Sec. 6.1.1 is "
         "released at every sample whatever its state before (a held law lets go above hold_exit), "
         "so the law is "
         "the slewed atan2 of (6.3); enclosure: the least |V_d|",
         b.flow_ok ? I(b.speed_min, INFINITY) : I::Entire(),
         b.flow_ok ? I((I(b.speed_min) - I(in.law.hold_exit)).lo(), INFINITY) : I::Entire(),
         flow_detail);
    if (in.thrusters.enabled) {
      const I force = internal::ToInterval(b.force);
      // A lower bound of the margin (the forces' enclosure may be wider than their range).
      const I margin = b.flow_ok ? I(math::Min(I(in.thrusters.max_forward) - I(force.hi()),
                                               I(force.lo()) + I(in.thrusters.max_reverse))
                                         .lo(),
                                     INFINITY)
                                 : I::Entire();
      Push(&cert, ModeKey(m, "thrusters"),
           "both commanded thruster forces in (-thrusters.max_reverse, thrusters.max_forward) at "
           "every period of G from "
           "S_m(radius): no "
           "saturation, the plant receives the commanded tau; enclosure: the forces (N)",
           b.flow_ok ? force : I::Entire(), margin, flow_detail);
    }
    const bool finite = std::isfinite(b.offset) && std::isfinite(b.gain);
    const I a = finite ? I(b.offset) : I::Entire();
    const I s = finite ? I(b.gain) : I::Entire();
    // The image's largest |z| over the set: at least the centre's, at most a + sigma radius.
    const I image = finite ? I(b.offset_lo, (a + s * I(mode.radius)).hi()) : I::Entire();
    Push(&cert, ModeKey(m, "contraction"),
         "with G = F^steps (map.steps periods): |U_m (G(xi) - centre_m)| <= a + sigma |U_m (xi - "
         "centre_m)| <= a + sigma "
         "radius < radius on S_m(radius), a >= |U_m (G(centre_m) - centre_m)| and sigma >= |U_m DG "
         "U_m^-1|_2 over the set "
         "(validated flow on first-order jets through every period, the norm by an interval "
         "Cholesky); enclosure: a + "
         "sigma radius",
         image, I(mode.radius) - image, flow_detail);
    if (finite && b.gain < 1.0) {
      sigma[m] = s;
      rho_inf[m] = a / (I(1.0) - s);
    }
  }
  // Each switch: from segment k's set after the most multiples of `steps` periods the segment
  // surely holds, then any number j < steps of single periods, then the period across the switch,
  // into segment k+1's set.
  for (std::size_t k = 0; k + 1 < in.segments.size(); ++k) {
    const int from = in.segments[k].mode;
    const int to = in.segments[k + 1].mode;
    const std::size_t f = static_cast<std::size_t>(from);
    const HeadingSampledMode& a = in.modes[f];
    const double periods = std::max(0.0, std::floor(in.segments[k].duration / in.period) - 2.0);
    const double maps = std::floor(periods / in.steps);
    I rho = I(a.radius);
    if (sigma[f].hi() < 1.0)
      rho = math::Min(rho_inf[f] + exp(log(sigma[f]) * I(maps)) * (I(a.radius) - rho_inf[f]),
                      I(a.radius));
    const double rho_hi = rho.hi();
    // The image's largest |z| over the set: at least the largest certified point's, at most the
    // largest a + sigma rho over j.
    I image(0.0);
    double certified = 0.0;
    int certified_j = 0;
    bool ok = true;
    for (int j = 0; j < in.steps && ok; ++j) {
      const HeadingStepBound b = BoundHeadingSteps(in, from, rho_hi, to, j, true);
      ok = b.flow_ok && b.speed_min > in.law.hold_exit &&
           (!in.thrusters.enabled ||
            (b.force.hi < in.thrusters.max_forward && b.force.lo > -in.thrusters.max_reverse));
      if (b.offset_lo > certified) {
        certified = b.offset_lo;
        certified_j = j;
      }
      if (ok) {
        image = math::Max(image, I(b.offset) + I(b.gain) * I(rho_hi));
        e_switch.push_back(internal::ToInterval(b.e_norm));
      }
    }
    image = ok ? I(std::fmin(certified, image.hi()), image.hi()) : I(certified, INFINITY);
    const double radius_to = in.modes[static_cast<std::size_t>(to)].radius;
    const I margin = I(radius_to) - image;
    std::string detail =
        ok ? "rho = " + FormatValue(rho_hi) : "a run's flow or side condition failed";
    if (certified > radius_to) {
      detail += "; certified point: xi = mode[" + std::to_string(from) +
                "].centre (in S_m(rho)) maps, after " + std::to_string(certified_j) +
                " further periods and for every switch time theta in [0, period], to "
                "|U_n (xi' - centre_n)| >= " +
                FormatValue(certified) + " > radius_n = " + FormatValue(radius_to);
    }
    Push(&cert, SegmentKey(k, "entry"),
         "after the segment's " + FormatValue(maps) +
             " whole runs of `steps` periods (of at least floor(duration / period) "
             "- 2 periods) from S_m(radius), the state is in S_m(rho), rho = rho_inf + sigma^runs "
             "(radius - rho_inf); then for "
             "every j < steps further periods and the period across the switch it lands in "
             "S_n(radius_n), n = segment[k+1].mode, "
             "with the side conditions (hold released, thrusters inside their limits) on every "
             "period: |U_n (G(xi) - centre_n)| "
             "<= a + sigma rho; enclosure: the largest a + sigma rho over j",
         image, margin, detail);
  }

  if (cert.verdict() == Verdict::kPassed) {
    double kappa_max = 0.0;
    for (std::size_t m = 0; m < in.modes.size(); ++m) {
      if (used[m]) kappa_max = std::fmax(kappa_max, std::fabs(in.modes[m].curvature));
    }
    I e(0.0);
    double u_lo = INFINITY;
    double u_hi = -INFINITY;
    I v(0.0);
    I r(0.0);
    I phi(0.0);
    I force(0.0);
    for (std::size_t m = 0; m < in.modes.size(); ++m) {
      if (!used[m]) continue;
      const HeadingSampledMode& mode = in.modes[m];
      const IntervalMatrix<kDims> inv = InverseUpperTriangular<kDims>(mode.factor);
      const HeadingStepBound& b = bounds[m];
      e = I::Hull(e, internal::ToInterval(b.e_norm));
      u_lo = std::fmin(u_lo, b.tube[3].lo);
      u_hi = std::fmax(u_hi, b.tube[3].hi);
      v = I::Hull(v, abs(internal::ToInterval(b.tube[4])));
      r = I::Hull(r, abs(internal::ToInterval(b.tube[5])));
      // psi - chi(t) over a period: psi in the frame of its start, less the course turned since.
      // (the largest used curvature: a period across a switch turns by at most that much)
      phi = I::Hull(
          phi, abs(internal::ToInterval(b.tube[2])) + I(kappa_max) * I(in.speed) * I(in.period));
      force = I::Hull(force, abs(internal::ToInterval(b.force)));
      const I e_centre = sqrt(sqr(I(mode.centre(0))) + sqr(I(mode.centre(1))));
      const I e_rows = sqrt(sqr(Norm(inv[0])) + sqr(Norm(inv[1])));
      cert.conclusions[ModeKey(m, "rho_inf")] = {0.0, rho_inf[m].hi()};
      cert.conclusions[ModeKey(m, "sigma")] = {0.0, sigma[m].hi()};
      cert.conclusions[ModeKey(m, "bound.e_ultimate")] = {0.0,
                                                          (e_centre + e_rows * rho_inf[m]).hi()};
    }
    for (const I& x : e_switch) e = I::Hull(e, x);
    auto up = [](const I& x) { return Bounds{0.0, x.hi()}; };
    cert.conclusions["bound.e"] = up(e);
    cert.conclusions["range.u"] = {u_lo, u_hi};
    cert.conclusions["bound.v"] = up(v);
    cert.conclusions["bound.r"] = up(r);
    cert.conclusions["bound.phi"] = up(phi);
    cert.conclusions["bound.thruster_force"] = up(force);
    cert.conclusions["period"] = {in.period, in.period};
    cert.scope =
        "for the heading/surge loop sampled and held every `period` s, and for a trajectory whose "
        "sample state at the "
        "first sample instant of some segment k lies in S_m(mode[m].radius), m = segment[k].mode: "
        "for the rest of the "
        "mission, at every time, |e| <= bound.e, u in range.u, |v| <= bound.v, |r| <= bound.r and "
        "|psi - chi| <= "
        "bound.phi, and the commanded thruster forces stay within bound.thruster_force" +
        std::string(in.thrusters.enabled ? " (inside the limits: no saturation)" : "") +
        "; every `steps` periods from the segment's first sample instant the sample state is in "
        "S_m(rho_j), rho_(j+1) = "
        "rho_inf + sigma (rho_j - rho_inf), so it tends into S_m(mode[m].rho_inf), where |e| <= "
        "mode[m].bound.e_ultimate; "
        "at each switch it is in the next segment's set";
  }
  cert.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return cert;
}

}  // namespace shoal::proofs
