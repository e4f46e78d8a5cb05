#include "checks/bounds/input_bounds.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "core/common/validate.h"
#include "core/math/scalar.h"

namespace shoal::checks {

namespace {

InputBound Measured(double value, const std::string& what, const std::string& note) {
  return {value, {proofs::Source::kMeasured, what + ", " + note}};
}

}  // namespace

std::string MeasuringWindow::Describe() const {
  return FormatValue(from) + " s <= t <= the end - " + FormatValue(end_margin) + " s";
}

double LoopSignals::GammaUTildeNorm(std::size_t k) const {
  return Vector2<double>(u_tilde[k](0), -delta * u_tilde[k](1)).norm() /
         std::max(1.0, std::abs(delta));
}

// The deviation state m = [logged pd - the mission's pd, the integral of dw] of a manoeuvring
// target (dw is held over each step, so its integral is a sum) with the step's [dV, dw], as
// ApplyLeaderManoeuvre takes them.
std::vector<PathSample<double>> LeaderTargets(const Scenario& scenario, std::size_t index,
                                              const SimulationResult& r) {
  const VehicleConfig& v = scenario.vehicles[index];
  const PerturbationSchedule& schedule = v.perturbation;
  const Mission mission(scenario.mission);
  std::vector<PathSample<double>> out;
  out.reserve(r.time.size());
  if (schedule.manoeuvre.empty()) {
    for (double t : r.time) out.push_back(mission.Evaluate(t));
    return out;
  }
  const std::vector<double>& pd_x = r.Series(v.name, Signal::kPdX);
  const std::vector<double>& pd_y = r.Series(v.name, Signal::kPdY);
  double course = 0.0;  // m(2)
  long step = 0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    const double t = r.time[k];
    for (const long row_step = std::lround(t / scenario.dt); step < row_step; ++step) {
      course += schedule.ManoeuvreAt(static_cast<double>(step) * scenario.dt)(1) * scenario.dt;
    }
    const PathSample<double> nominal = mission.Evaluate(t);
    const Vector3<double> m(pd_x[k] - nominal.pd_I(0), pd_y[k] - nominal.pd_I(1), course);
    out.push_back(ApplyLeaderManoeuvre<double>(nominal, m, schedule.ManoeuvreAt(t)));
  }
  return out;
}

LoopSignals CalcLoopSignals(const Scenario& scenario, const SimulationResult& r, std::size_t index,
                            bool scheduled_current) {
  if (index >= scenario.vehicles.size()) {
    ThrowParameterError(
        "vehicle index", std::to_string(index),
        "must be below the scenario's " + std::to_string(scenario.vehicles.size()) + " vehicles");
  }
  const VehicleConfig& v = scenario.vehicles[index];
  const bool leader = v.role == VehicleRole::kLeader;
  const bool full_information = v.controller == ControllerKind::kFullInformation;
  const bool estimate_error = v.perturbation.kind == PerturbationSchedule::Kind::kEstimateError;
  const bool current_step = scheduled_current && v.in_current &&
                            v.perturbation.kind == PerturbationSchedule::Kind::kCurrent;
  auto col = [&](Signal s) -> const std::vector<double>& { return r.Series(index, s); };
  const std::vector<double>& psi = col(Signal::kPsi);
  const std::vector<double>& sway = col(Signal::kV);
  const std::vector<double>& u_tilde = col(Signal::kUTilde);
  const std::vector<double>& r_tilde = col(Signal::kRTilde);
  const std::vector<double>& pd_x = col(Signal::kPdX);
  const std::vector<double>& pd_y = col(Signal::kPdY);
  const Vector2<double> current = v.in_current ? scenario.current_I : Vector2<double>::Zero();
  const std::vector<PathSample<double>> targets =
      leader ? LeaderTargets(scenario, index, r) : std::vector<PathSample<double>>{};
  // A follower's estimate series: relative position pd_dot_x, pd_dot_y, vc_hat_x, vc_hat_y;
  // ranges d_hat_x, d_hat_y.
  const std::vector<double>* follower_a = nullptr;
  const std::vector<double>* follower_b = nullptr;
  const std::vector<double>* follower_c = nullptr;
  const std::vector<double>* follower_d = nullptr;
  if (v.role == VehicleRole::kRelativePosition) {
    follower_a = &col(Signal::kPdDotX);
    follower_b = &col(Signal::kPdDotY);
    follower_c = &col(Signal::kVcHatX);
    follower_d = &col(Signal::kVcHatY);
  } else if (v.role == VehicleRole::kRanges) {
    follower_a = &col(Signal::kDHatX);
    follower_b = &col(Signal::kDHatY);
  }
  const std::size_t rows = r.time.size();
  LoopSignals s;
  s.t = r.time;
  s.duration = r.duration;
  s.delta = v.outer.delta;
  s.u_tilde.resize(rows);
  s.v = sway;
  s.d.resize(rows);
  s.d_hat.resize(rows);
  s.w.resize(rows);
  for (std::size_t k = 0; k < rows; ++k) {
    const double t = r.time[k];
    Vector2<double>& d = s.d[k];
    Vector2<double>& d_hat = s.d_hat[k];
    // The current that acts (with a scheduled step); the vehicle knows only the constant one.
    const Vector2<double> acting =
        current_step ? Vector2<double>(current + v.perturbation.ValueAt(t)) : current;
    if (leader) {
      d = targets[k].pd_dot_I - acting;
      d_hat = CalcDisturbanceEstimate(v.disturbance, targets[k].pd_dot_I, current);
      if (estimate_error) d_hat -= v.perturbation.ValueAt(t);
      if (full_information) d_hat = targets[k].pd_dot_I - current;
    } else {
      // A follower's target moves with the leader's true path, not the nominal one its
      // broadcast describes: its true velocity is the central difference of the logged target
      // (one-sided at the ends).
      const std::size_t a = k == 0 ? 0 : k - 1;
      const std::size_t b = std::min(rows - 1, k + 1);
      const Vector2<double> pd_dot =
          b > a ? Vector2<double>(Vector2<double>(pd_x[b] - pd_x[a], pd_y[b] - pd_y[a]) /
                                  (r.time[b] - r.time[a]))
                : Vector2<double>::Zero();
      d = pd_dot - acting;
      if (v.role == VehicleRole::kRelativePosition) {
        // (5.14) with the observer's Vc_hat, less a scheduled estimate error.
        d_hat = Vector2<double>((*follower_a)[k], (*follower_b)[k]) -
                Vector2<double>((*follower_c)[k], (*follower_d)[k]);
        if (estimate_error) d_hat -= v.perturbation.ValueAt(t);
      } else {
        d_hat = Vector2<double>((*follower_a)[k], (*follower_b)[k]);
      }
    }
    s.u_tilde[k] = Vector2<double>(u_tilde[k], r_tilde[k]);
    // (4.12); with (4.8) the sway is fed forward, so [0, v] is not an input.
    s.w[k] = Vector2<double>(u_tilde[k], -v.outer.delta * r_tilde[k]) +
             Vector2<double>(0.0, full_information ? 0.0 : sway[k]) -
             Rotation(psi[k]).transpose() * (d - d_hat);
  }
  return s;
}

void InputBounds::ApplyTo(proofs::Prop42Inputs* in,
                          std::map<std::string, proofs::Provenance>* provenance) const {
  in->u_tilde = u_tilde.value;
  in->v = v.value;
  in->d_tilde = d_tilde.value;
  (*provenance)["bound.u_tilde"] = u_tilde.provenance;
  (*provenance)["bound.v"] = v.provenance;
  (*provenance)["bound.d_tilde"] = d_tilde.provenance;
  if (UsesW()) {
    in->w = w.value;
    proofs::Provenance p = w.provenance;
    p.detail += " (used for W; the component bounds are for information)";
    (*provenance)["bound.w"] = p;
  } else {
    in->w = -1.0;
    provenance->erase("bound.w");
  }
}

void ValidateInputBoundOptions(const InputBoundOptions& o) {
  if (!(o.factor >= 1.0 && std::isfinite(o.factor))) {
    ThrowParameterError("--bound-factor", FormatValue(o.factor), "must be finite and >= 1");
  }
  RequireNonNegative(o.window_option, o.window.from);
  RequireNonNegative("measuring window end margin", o.window.end_margin);
  const bool lo_given = o.delta_lo == o.delta_lo, hi_given = o.delta_hi == o.delta_hi;
  if (lo_given != hi_given ||
      (lo_given && !(std::isfinite(o.delta_lo) && o.delta_lo <= o.delta_hi && o.delta_hi < 0.0))) {
    ThrowParameterError("input bounds: delta range",
                        "[" + FormatValue(o.delta_lo) + ", " + FormatValue(o.delta_hi) + "]",
                        "must be both given, finite, lo <= hi < 0 (4.6)");
  }
  for (const GivenBound* g : {&o.u_tilde, &o.v, &o.d_tilde}) {
    if (g->given()) RequireNonNegative(g->option, g->value);
  }
}

InputBounds ReduceLoopSignals(const LoopSignals& s,
                              const std::function<bool(std::size_t)>& in_window, double factor,
                              const std::string& note, double delta_lo, double delta_hi) {
  // The deltas the bounds must hold for: the vehicle's own, or both ends of a range (|w| is
  // convex in delta), and for u~ also |delta| = 1 inside it (|Gamma u~| / |Gamma| peaks there).
  std::vector<double> deltas = {s.delta};
  if (delta_lo == delta_lo && delta_hi == delta_hi) {
    deltas = {delta_lo, delta_hi};
    if (delta_lo < -1.0 && delta_hi > -1.0) deltas.push_back(-1.0);
  }
  double u = 0.0, sway = 0.0, d_tilde = 0.0, w = 0.0;
  for (std::size_t k = 0; k < s.t.size(); ++k) {
    if (!in_window(k)) continue;
    for (const double delta : deltas) {
      const double gu = Vector2<double>(s.u_tilde[k](0), -delta * s.u_tilde[k](1)).norm() /
                        std::max(1.0, std::abs(delta));
      if (std::isfinite(gu)) u = std::max(u, gu);
      // w (4.12) at this delta: its second component has -delta (r - r_d).
      const Vector2<double> w_delta =
          s.w[k] - Vector2<double>(0.0, (delta - s.delta) * s.u_tilde[k](1));
      const double wn = w_delta.norm();
      if (std::isfinite(wn)) w = std::max(w, wn);
    }
    if (std::isfinite(s.v[k])) sway = std::max(sway, std::abs(s.v[k]));
    const double dt = (s.d[k] - s.d_hat[k]).norm();
    if (std::isfinite(dt)) d_tilde = std::max(d_tilde, dt);
  }
  const std::string over = deltas.size() > 1 ? " over delta in [" + FormatValue(delta_lo) + ", " +
                                                   FormatValue(delta_hi) + "]"
                                             : "";
  InputBounds out;
  out.u_tilde = Measured(u * factor, "max |Gamma [u - u_d, r - r_d]| / |Gamma|" + over, note);
  out.v = Measured(sway * factor, "max |v|", note);
  out.d_tilde = Measured(d_tilde * factor, "max |d - d_hat|", note);
  out.w = Measured(w * factor, "max |w(t)| of (4.12)" + over, note);
  return out;
}

std::optional<InputBound> ExogenousDTilde(const Scenario& scenario, std::size_t index) {
  if (index >= scenario.vehicles.size()) {
    ThrowParameterError(
        "vehicle", std::to_string(index),
        "must be < " + std::to_string(scenario.vehicles.size()) + " (the scenario's vehicles)");
  }
  const VehicleConfig& v = scenario.vehicles[index];
  const Vector2<double> current = v.in_current ? scenario.current_I : Vector2<double>::Zero();
  const bool leader = v.role == VehicleRole::kLeader;
  // A scheduled estimate error or current makes d~ a signal of the run, not a fact of the scenario.
  const bool scheduled_error =
      v.perturbation.kind == PerturbationSchedule::Kind::kEstimateError ||
      (v.in_current && v.perturbation.kind == PerturbationSchedule::Kind::kCurrent);
  if (!leader || scheduled_error) return std::nullopt;
  if (v.controller == ControllerKind::kFullInformation) {
    return InputBound{
        0.0, {proofs::Source::kExogenous, "0: (4.8) is given the exact d (by construction)"}};
  }
  if (v.disturbance == DisturbanceSource::kExact) {
    return InputBound{0.0,
                      {proofs::Source::kExogenous,
                       "0: the vehicle is given the exact d = pd_dot - Vc (by construction)"}};
  }
  if (v.disturbance == DisturbanceSource::kTargetVelocity) {
    return InputBound{
        current.norm(),
        {proofs::Source::kExogenous, "|Vc| = " + FormatValue(current.norm()) +
                                         " m/s: the current is ignored (by construction)"}};
  }
  if (v.disturbance == DisturbanceSource::kZero && v.perturbation.manoeuvre.empty()) {
    // |d| = |pd_dot - Vc| <= |pd_dot| + |Vc|, and the mission's target moves at its speed (or
    // stands still after the end).
    const double bound = scenario.mission.speed + current.norm();
    return InputBound{bound,
                      {proofs::Source::kExogenous,
                       "mission speed + |Vc| = " + FormatValue(bound) +
                           " m/s: no feedforward, |d| <= |pd_dot| + |Vc| (by construction)"}};
  }
  return std::nullopt;
}

InputBounds MeasureInputBounds(const Scenario& scenario, const SimulationResult& r,
                               std::size_t index, const InputBoundOptions& o) {
  ValidateInputBoundOptions(o);
  if (scenario.realism.enabled) {
    ThrowParameterError("realism.enabled", "true",
                        "the input-bound policy reads the continuous loop, and under the Ch. 6 "
                        "realism a vehicle's d_hat, "
                        "current and rates are not those: certify a scenario without it");
  }
  const LoopSignals signals = CalcLoopSignals(scenario, r, index, true);
  const auto in_window = [&](std::size_t k) {
    return o.window.Contains(signals.t[k], signals.duration);
  };
  std::size_t rows = 0;
  for (std::size_t k = 0; k < signals.t.size(); ++k) rows += in_window(k) ? 1 : 0;
  if (rows == 0) {
    ThrowParameterError(o.window_option, FormatValue(o.window.from),
                        "the measuring window " + o.window.Describe() +
                            " holds no row of the run (duration " + FormatValue(r.duration) +
                            " s): start it earlier");
  }
  const double spacing = signals.t.size() > 1 ? signals.t[1] - signals.t[0] : 0.0;
  const std::string note =
      "measured from " + (o.run.empty() ? "a simulation of " + scenario.name : o.run) + " for " +
      o.window.Describe() + ", the largest of " + std::to_string(rows) + " rows " +
      FormatValue(spacing) + " s apart x " + FormatValue(o.factor) +
      ", not inflated by a proved bound on the motion between rows: an observation, not a proof";
  InputBounds out = ReduceLoopSignals(signals, in_window, o.factor, note, o.delta_lo, o.delta_hi);
  const auto given = [](const GivenBound& g, proofs::Source source) {
    return InputBound{g.value, {source, "given with " + g.option}};
  };
  // u~ and v are states of the loop: a bound given on them is assumed.
  if (o.u_tilde.given()) out.u_tilde = given(o.u_tilde, proofs::Source::kAssumed);
  if (o.v.given()) out.v = given(o.v, proofs::Source::kAssumed);
  // d~ is an input from outside the loop: given, or fixed by the scenario where it can be.
  if (o.d_tilde.given()) {
    out.d_tilde = given(o.d_tilde, proofs::Source::kExogenous);
  } else if (const std::optional<InputBound> exogenous = ExogenousDTilde(scenario, index)) {
    out.d_tilde = *exogenous;
  }
  // |w| directly only when nothing is given: a given bound keeps the component form.
  if (o.u_tilde.given() || o.v.given() || o.d_tilde.given()) out.w.value = -1.0;
  return out;
}

}  // namespace shoal::checks
