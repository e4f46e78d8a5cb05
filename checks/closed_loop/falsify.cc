#include "checks/closed_loop/falsify.h"

#include <cmath>
#include <string>
#include <vector>

#include "checks/closed_loop/plan.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/control/closed_loop.h"

namespace shoal::checks {

namespace {

// A point of {V_m = level} where V_m_dot / V_m is largest, by the planner's ascent from a random
// direction.
Vector6<double> AscentPoint(const proofs::ClosedLoopInputs& in, int m, double level, Random* rng) {
  Vector6<double> z;
  for (int i = 0; i < 6; ++i) z(i) = rng->Normal();
  return AscendRelativeRate(in, m, level, z).x;
}

Vector6<double> RandomPoint(const proofs::ClosedLoopMode& mode, double level, Random* rng) {
  Vector6<double> z;
  for (int i = 0; i < 6; ++i) z(i) = rng->Normal();
  return ClosedLoopStateAt(mode, z * (std::sqrt(level) / z.norm()));
}

}  // namespace

ClosedLoopFalsification FalsifyClosedLoop(const proofs::ClosedLoopInputs& in,
                                          const ClosedLoopFalsifyOptions& o) {
  if (in.period > 0.0) {
    ThrowParameterError("closed_loop.period", FormatValue(in.period),
                        "must be 0: the falsifier integrates the continuous loop");
  }
  if (o.ascent_starts < 0 || o.random_starts < 0 || o.ascent_starts + o.random_starts < 1) {
    ThrowParameterError("falsify.starts",
                        std::to_string(o.ascent_starts) + " + " + std::to_string(o.random_starts),
                        "must be >= 0 each and >= 1 in all");
  }
  if (!(o.dt > 0.0 && o.dt <= 0.1))
    ThrowParameterError("falsify.dt", FormatValue(o.dt), "must be in (0, 0.1] s");
  if (!(o.tolerance >= 0.0 && o.tolerance <= 0.01))
    ThrowParameterError("falsify.tolerance", FormatValue(o.tolerance), "must be in [0, 0.01]");
  if (in.modes.empty() || in.segments.empty())
    ThrowParameterError("closed_loop.segments", "(none)", "must hold a mode and a segment");
  const OuterLoopController<double> outer(in.outer);
  const InnerLoopController<double> inner(in.model, in.inner);
  Random rng(DeriveSeed(o.seed, 0));
  ClosedLoopFalsification out;
  const auto fail = [&](const std::string& what) {
    if (!out.violated) out.violation = what;
    out.violated = true;
  };
  for (std::size_t k = 0; k < in.segments.size(); ++k) {
    const int m0 = in.segments[k].mode;
    const proofs::ClosedLoopMode& start_mode = in.modes[static_cast<std::size_t>(m0)];
    for (int s = 0; s < o.ascent_starts + o.random_starts; ++s) {
      const bool ascent = s < o.ascent_starts;
      Vector6<double> x = ascent ? AscentPoint(in, m0, start_mode.level(), &rng)
                                 : RandomPoint(start_mode, start_mode.level(), &rng);
      // Constant exogenous inputs in their bounds (the certificate holds for any in its boxes).
      const Vector2<double> current(in.current * (2.0 * rng.Uniform() - 1.0),
                                    in.current * (2.0 * rng.Uniform() - 1.0));
      const Vector2<double> d_tilde(in.d_tilde * (2.0 * rng.Uniform() - 1.0),
                                    in.d_tilde * (2.0 * rng.Uniform() - 1.0));
      const std::string name = "segment " + std::to_string(k) + " start, " +
                               (ascent ? "ascent" : "random") + " point " + std::to_string(s);
      ++out.trajectories;
      double t_mission = 0.0;
      for (std::size_t j = k; j < in.segments.size() && !out.violated; ++j) {
        const proofs::ClosedLoopMode& mode =
            in.modes[static_cast<std::size_t>(in.segments[j].mode)];
        const int m = in.segments[j].mode;
        const auto f = [&](const Vector6<double>& y) {
          return CalcPathFramePhysicalRates<double>(outer, inner, y, in.speed, mode.curvature,
                                                    current, d_tilde);
        };
        const double top = mode.level() * (1.0 + o.tolerance);
        if (proofs::ClosedLoopLyapunov(in, m, x) > top) {
          fail(name + ": entering segment " + std::to_string(j) +
               " at t = " + FormatValue(t_mission) +
               " s outside its set: V = " + FormatValue(proofs::ClosedLoopLyapunov(in, m, x)) +
               " > level[L] = " + FormatValue(mode.level()));
          break;
        }
        const auto steps = static_cast<long>(std::ceil(in.segments[j].duration / o.dt));
        const double h = in.segments[j].duration / static_cast<double>(steps);
        for (long i = 0; i < steps; ++i) {
          const Vector6<double> k1 = f(x);
          const Vector6<double> k2 = f(x + 0.5 * h * k1);
          const Vector6<double> k3 = f(x + 0.5 * h * k2);
          const Vector6<double> k4 = f(x + h * k3);
          x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
          t_mission += h;
          const double e_prime = std::hypot(x(0), x(1));
          out.max_e_prime = std::fmax(out.max_e_prime, e_prime);
          out.max_e = std::fmax(out.max_e, std::hypot(x(0) + in.outer.delta, x(1)));
          const double v = proofs::ClosedLoopLyapunov(in, m, x);
          if (!(v <= top)) {
            fail(name + ": left segment " + std::to_string(j) +
                 "'s set at t = " + FormatValue(t_mission) + " s: V = " + FormatValue(v) +
                 " > level[L] = " + FormatValue(mode.level()));
            break;
          }
        }
        if (out.violated) break;
        // The dwell obligations are the switches': the last segment has none.
        const double v_end = proofs::ClosedLoopLyapunov(in, m, x);
        if (j + 1 < in.segments.size() && !(v_end <= mode.level_inner() * (1.0 + o.tolerance))) {
          fail(name + ": at segment " + std::to_string(j) +
               "'s end (t = " + FormatValue(t_mission) + " s) V = " + FormatValue(v_end) +
               " > level[0] = " + FormatValue(mode.level_inner()) +
               ": the entry time did not fit in the segment");
        }
      }
    }
  }
  return out;
}

}  // namespace shoal::checks
