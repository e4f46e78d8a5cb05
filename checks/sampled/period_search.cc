#include "checks/sampled/period_search.h"

#include <algorithm>
#include <chrono>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include "checks/closed_loop/plan.h"
#include "core/common/validate.h"
#include "core/guidance/mission.h"
#include "core/sim/simulation.h"
#include "proofs/closed_loop.h"

namespace shoal::checks {

namespace {

void Validate(const Scenario& scenario, std::size_t vehicle, const PeriodSearchOptions& o) {
  if (vehicle >= scenario.vehicles.size()) {
    ThrowParameterError(
        "--vehicle", std::to_string(vehicle),
        "must be < " + std::to_string(scenario.vehicles.size()) + " (the scenario's vehicles)");
  }
  RequirePositive("period_search.tolerance", o.tolerance);
  RequirePositive("period_search.min_period", o.min_period);
  RequirePositive("period_search.max_simulated_period", o.max_simulated_period);
  RequirePositive("period_search.divergence_factor", o.divergence_factor);
  if (o.max_boxes < 1)
    ThrowParameterError("period_search.max_boxes", std::to_string(o.max_boxes), "must be >= 1");
  if (o.threads < 1)
    ThrowParameterError("period_search.threads", std::to_string(o.threads), "must be >= 1");
}

// max |e| of the vehicle after the mission's first switch (the whole run for one segment).
double MaxErrorAfterFirstSwitch(const Scenario& scenario, std::size_t vehicle) {
  const SimulationResult r = Simulate(scenario);
  const Mission mission(scenario.mission);
  const double from =
      mission.segments().size() > 1 ? mission.segments()[1].s_start / mission.speed() : 0.0;
  const std::vector<double>& ex = r.Series(vehicle, Signal::kEX);
  const std::vector<double>& ey = r.Series(vehicle, Signal::kEY);
  double most = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    if (r.time[k] < from) continue;
    const double e = std::hypot(ex[k], ey[k]);
    most = std::isfinite(e) ? std::max(most, e) : INFINITY;
  }
  return most;
}

SimulatedPeriod SimulateAt(Scenario scenario, std::size_t vehicle, double period, double dt,
                           double threshold) {
  scenario.dt = dt;
  scenario.vehicles[vehicle].control_rate = 1.0 / period;
  scenario.vehicles[vehicle].inner_rate = 0.0;
  SimulatedPeriod out{period, dt, MaxErrorAfterFirstSwitch(scenario, vehicle), false};
  out.diverged = !(out.max_error <= threshold);
  return out;
}

}  // namespace

PeriodSandwich FindDivergingPeriod(const Scenario& scenario, std::size_t vehicle,
                                   const PeriodSearchOptions& o) {
  Validate(scenario, vehicle, o);
  PeriodSandwich out;
  Scenario continuous = scenario;
  continuous.vehicles[vehicle].control_rate = 0.0;
  continuous.vehicles[vehicle].inner_rate = 0.0;
  out.continuous_max_error = MaxErrorAfterFirstSwitch(continuous, vehicle);
  const double threshold = std::max(1.0, o.divergence_factor * out.continuous_max_error);
  out.diverging = NAN;
  out.stable = 0.0;
  const double dt = scenario.dt;
  const auto steps = static_cast<int>(std::floor(o.max_simulated_period / dt + 1e-9));
  int first = -1;
  for (int j = 1; j <= steps; ++j) {
    const SimulatedPeriod s = SimulateAt(scenario, vehicle, j * dt, dt, threshold);
    out.simulated.push_back(s);
    if (s.diverged) {
      first = j;
      out.diverging = s.period;
      out.diverging_max_error = s.max_error;
      break;
    }
    out.stable = s.period;
  }
  if (first > 1) {
    // Refine between (first - 1) dt and first dt on dt / 10.
    const double fine = dt / 10.0;
    for (int k = 10 * (first - 1) + 1; k < 10 * first; ++k) {
      const SimulatedPeriod s = SimulateAt(scenario, vehicle, k * fine, fine, threshold);
      out.simulated.push_back(s);
      if (s.diverged) {
        out.diverging = s.period;
        out.diverging_max_error = s.max_error;
        break;
      }
      out.stable = s.period;
    }
  }
  if (std::isfinite(out.diverging)) {
    const SimulatedPeriod& w = out.simulated.back();
    out.witness = "shoal simulate " + scenario.name + " --set dt=" + FormatValue(w.dt) +
                  " --set 'vehicles[" + std::to_string(vehicle) +
                  "].controller.rate=" + FormatValue(1.0 / w.period) + "'";
  }
  return out;
}

PeriodScreen ScreenSampledPeriod(const Scenario& scenario, std::size_t vehicle, double period,
                                 const PeriodSearchOptions& o) {
  Validate(scenario, vehicle, o);
  ClosedLoopPlanOptions plan;
  plan.period = period;
  const proofs::ClosedLoopInputs in = PlanClosedLoop(scenario, vehicle, plan);
  std::mt19937_64 rng(20140101);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  PeriodScreen out{period, -INFINITY, 0, 0};
  for (std::size_t m = 0; m < in.modes.size(); ++m) {
    const proofs::ClosedLoopMode& mode = in.modes[m];
    for (std::size_t b = 0; b < mode.rates.size(); ++b) {
      for (int k = 0; k < o.screen_points; ++k) {
        std::array<double, 6> y{};
        double norm2 = 0.0;
        for (double& yi : y) {
          yi = normal(rng);
          norm2 += yi * yi;
        }
        const double level = mode.levels[b] + uniform(rng) * (mode.levels[b + 1] - mode.levels[b]);
        for (double& yi : y) yi *= std::sqrt(level / norm2);
        y[5] = mode.centre(5) + y[5] / mode.factor(5, 5);  // z_5 = U_55 (r - centre_5)
        std::array<proofs::Bounds, 6> point;
        for (std::size_t d = 0; d < 6; ++d) point[d] = {y[d], y[d]};
        const std::array<proofs::Bounds, 2> offset =
            proofs::ClosedLoopHoldOffsetEnclosure(in, static_cast<int>(m), point);
        for (const double o0 : {offset[0].lo, offset[0].hi}) {
          for (const double o1 : {offset[1].lo, offset[1].hi}) {
            const double g = proofs::ClosedLoopBandFunction(in, static_cast<int>(m), mode.rates[b],
                                                            y, {o0, o1}) /
                             level;
            if (g > out.worst) out = {period, g, static_cast<int>(m), static_cast<int>(b)};
          }
        }
      }
    }
  }
  return out;
}

double BisectPeriod(const std::function<proofs::Verdict(double)>& passes, double start,
                    double upper, const PeriodSearchOptions& o, std::vector<PeriodTrial>* trials) {
  // A NaN or a zero here would never end the halving or the bisection.
  RequirePositive("period_search.start", start);
  RequirePositive("period_search.upper", upper);
  RequirePositive("period_search.tolerance", o.tolerance);
  RequirePositive("period_search.min_period", o.min_period);
  const auto test = [&](double h) {
    const auto began = std::chrono::steady_clock::now();
    const proofs::Verdict v = passes(h);
    trials->push_back(
        {h, v, std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count()});
    return v == proofs::Verdict::kPassed;
  };
  double hi = upper;
  double lo = std::min(start, upper);
  while (!test(lo)) {
    hi = lo;
    lo /= 2.0;
    if (lo < o.min_period) return 0.0;
  }
  while (hi / lo > 1.0 + o.tolerance) {
    const double mid = std::sqrt(lo * hi);
    if (test(mid)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

PeriodSandwich SearchSampledPeriod(const Scenario& scenario, std::size_t vehicle,
                                   const PeriodSearchOptions& o) {
  PeriodSandwich out = FindDivergingPeriod(scenario, vehicle, o);
  const double upper = std::isfinite(out.diverging) ? out.diverging : o.max_simulated_period;
  // The screen first (seconds a period), then certificates only where the screen allows them.
  std::vector<PeriodTrial> screened;
  const auto screen = [&](double h) {
    out.screens.push_back(ScreenSampledPeriod(scenario, vehicle, h, o));
    if (!out.screens.back().passes() && (out.screen_failed == 0.0 || h < out.screen_failed))
      out.screen_failed = h;
    return out.screens.back().passes() ? proofs::Verdict::kPassed : proofs::Verdict::kInconclusive;
  };
  out.screen_passed = BisectPeriod(screen, upper / 64.0, upper, o, &screened);
  if (out.screen_failed == 0.0) out.screen_failed = upper;
  ClosedLoopPlanOptions plan;
  plan.max_boxes = o.max_boxes;
  double lowest = 0.0;
  const auto certify = [&](double h) {
    plan.period = h;
    proofs::ClosedLoopInputs in = PlanClosedLoop(scenario, vehicle, plan);
    in.threads = o.threads;
    proofs::Certificate c = proofs::CertifyClosedLoop(in);
    const proofs::Verdict v = c.verdict();
    // The certificate kept: the largest that passed, else the one at the smallest period tried.
    if (v == proofs::Verdict::kPassed && h > out.certified) {
      out.certified = h;
      out.certificate = std::move(c);
    } else if (out.certified == 0.0 && (lowest == 0.0 || h < lowest)) {
      lowest = h;
      out.certificate = std::move(c);
    }
    return v;
  };
  if (out.screen_passed > 0.0) {
    BisectPeriod(certify, out.screen_passed, out.screen_failed, o, &out.trials);
  } else {
    // The screen passed nowhere: one certificate at the smallest period it tried, so that the
    // result is a certificate with its own verdict (not passed, most likely) and not an empty one.
    const double h = out.screens.back().period;
    const auto start = std::chrono::steady_clock::now();
    const proofs::Verdict v = certify(h);
    out.trials.push_back(
        {h, v, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()});
  }
  return out;
}

}  // namespace shoal::checks
