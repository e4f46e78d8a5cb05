// The sampled certificate (issue 16, part 2; proofs/sampled.md): the closed-loop certificate with
// (4.11) sampled and held. The hold's enclosures against sampled trajectories integrated in double,
// the band enclosure with the hold against the function, (4.24) along the loop against finite
// differences of the command, a band that passes at a fast rate and its negative controls, recheck
// and tampering, refusals, and S1's sampled run against the planned sets.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "checks/closed_loop/plan.h"
#include "core/control/closed_loop.h"
#include "core/guidance/mission.h"
#include "core/sim/simulation.h"
#include "proofs/closed_loop.h"
#include "proofs/interval/jet2.h"
#include "proofs/recheck.h"
#include "tests/common/band_boxes.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

// S1's sampled plan at `period`, planned once per period (the plan's ascent and hold covers take
// seconds).
ClosedLoopInputs SampledPlan(double period) {
  static std::map<double, ClosedLoopInputs> plans;
  auto it = plans.find(period);
  if (it == plans.end()) {
    checks::ClosedLoopPlanOptions o;
    o.period = period;
    it = plans.emplace(period, checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0, o)).first;
  }
  return it->second;
}

// y = [z_0 .. z_4, r] of a physical state in mode m's coordinates.
std::array<double, 6> YOf(const ClosedLoopMode& mode, const Vector6<double>& x) {
  std::array<double, 6> y{};
  for (int i = 0; i < 5; ++i) {
    for (int j = i; j < 6; ++j)
      y[static_cast<std::size_t>(i)] += mode.factor(i, j) * (x(j) - mode.centre(j));
  }
  y[5] = x(5);
  return y;
}

// A state with V_m = level * fraction in direction w (|w| = 1 in z).
Vector6<double> StateAt(const ClosedLoopMode& mode, const std::array<double, 6>& w, double level) {
  Eigen::Matrix<double, 6, 1> z;
  for (int i = 0; i < 6; ++i) z(i) = w[static_cast<std::size_t>(i)] * std::sqrt(level);
  const Eigen::Matrix<double, 6, 6> U = mode.factor.triangularView<Eigen::Upper>();
  return mode.centre + U.triangularView<Eigen::Upper>().solve(z);
}

// The vector tanh's Jacobian coefficient of u = x^2 + y^2 on Jet2 (the command rate (4.24) needs it
// on boxes across e' = 0, where the double formula divides by u).
template <typename T>
T Coefficient(const T& x, const T& y) {
  using math::VectorTanhJacobianCoefficient;  // unqualified: Jet2's own overload for a Jet2
  return VectorTanhJacobianCoefficient(T(x * x + y * y));
}

TEST_CASE(
    "Jet2: the vector tanh's Jacobian coefficient is enclosed with its derivatives across e' = 0",
    "[proofs][sampled][jet2]") {
  using J2 = Jet2<2>;
  REQUIRE(JacobianCoefficientSecondDerivative(Interval(0.0)).Contains(Interval(-68.0 / 105.0)));
  rc::prop("containment and agreement with central differences", [] {
    const double cx = *rc::gen::inRange(-100, 100) / 100.0;
    const double cy = *rc::gen::inRange(-100, 100) / 100.0;
    const double w = *rc::gen::inRange(1, 300) / 1000.0;
    const J2 over = Coefficient(J2::Variable(Interval(cx - w, cx + w), 0),
                                J2::Variable(Interval(cy - w, cy + w), 1));
    RC_ASSERT(over.v.IsFinite());
    for (int k = 0; k < 5; ++k) {
      const double px = cx - w + 2.0 * w * (*rc::gen::inRange(0, 1001) / 1000.0);
      const double py = cy - w + 2.0 * w * (*rc::gen::inRange(0, 1001) / 1000.0);
      const J2 at = Coefficient(J2::Variable(Interval(px), 0), J2::Variable(Interval(py), 1));
      RC_ASSERT(over.v.Contains(at.v));
      for (std::size_t i = 0; i < 2; ++i) RC_ASSERT(over.g[i].Contains(at.g[i]));
      for (std::size_t i = 0; i < 3; ++i) RC_ASSERT(over.h[i].Contains(at.h[i]));
      // Away from 0 (where the double formula cancels) the point jet is the derivative.
      if (px * px + py * py > 0.05) {
        const double h = 1e-4;
        const auto f = [](double x, double y) { return Coefficient(x, y); };
        const double fxx = (f(px + h, py) - 2.0 * f(px, py) + f(px - h, py)) / (h * h);
        const double fx = (f(px + h, py) - f(px - h, py)) / (2.0 * h);
        RC_ASSERT(std::abs(at.g[0].mid() - fx) < 1e-5);
        // c'' is enclosed, not evaluated (JacobianCoefficientSecondDerivative): the point's Hessian
        // is an interval that must hold the true second derivative.
        const Interval& hxx = at.h[static_cast<std::size_t>(HessianIndex(2, 0, 0))];
        RC_ASSERT(fxx >= hxx.lo() - 1e-3);
        RC_ASSERT(fxx <= hxx.hi() + 1e-3);
      }
    }
  });
}

TEST_CASE(
    "Sampled: the hold's enclosures contain the offset, the command rate and the state rate along "
    "held trajectories",
    "[proofs][sampled]") {
  const double h = 0.004;
  const ClosedLoopInputs plan = SampledPlan(h);
  const OuterLoopController<double> outer(plan.outer);
  const InnerLoopController<double> inner(plan.model, plan.inner);
  const Vector2<double> zero = Vector2<double>::Zero();
  rc::prop("containment", [&] {
    const auto m =
        static_cast<std::size_t>(*rc::gen::inRange(0, static_cast<int>(plan.modes.size())));
    const ClosedLoopMode& mode = plan.modes[m];
    std::array<double, 6> w{};
    double norm = 0.0;
    for (double& wi : w) {
      wi = *rc::gen::inRange(-1000, 1001) / 1000.0;
      norm += wi * wi;
    }
    RC_PRE(norm > 1e-6);
    for (double& wi : w) wi /= std::sqrt(norm);
    const double fraction = *rc::gen::inRange(0, 1001) / 1000.0;
    Vector6<double> x = StateAt(mode, w, mode.level() * fraction);
    const Vector2<double> held = CalcPathFrameCommand<double>(outer, x, plan.speed, zero, zero);
    const auto field = [&](const Vector6<double>& s) {
      const Vector2<double> offset =
          held - CalcPathFrameCommand<double>(outer, s, plan.speed, zero, zero);
      return CalcPathFrameHeldRates<double>(outer, inner, s, plan.speed, mode.curvature, zero, zero,
                                            offset);
    };
    const int steps = 40;
    const double dt = h / steps;
    for (int k = 1; k <= steps; ++k) {
      const Vector6<double> k1 = field(x);
      const Vector6<double> k2 = field(x + 0.5 * dt * k1);
      const Vector6<double> k3 = field(x + 0.5 * dt * k2);
      const Vector6<double> k4 = field(x + dt * k3);
      x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      // The claims are for trajectories in the sets; one that left it (none should: it starts
      // inside and the bands decrease) is not claimed.
      if (ClosedLoopLyapunov(plan, static_cast<int>(m), x) > mode.level()) return;
      const std::array<double, 6> y = YOf(mode, x);
      std::array<Bounds, 6> point;
      for (std::size_t d = 0; d < 6; ++d) point[d] = {y[d], y[d]};
      const std::array<Bounds, 2> o =
          ClosedLoopHoldOffsetEnclosure(plan, static_cast<int>(m), point);
      const Vector2<double> offset =
          held - CalcPathFrameCommand<double>(outer, x, plan.speed, zero, zero);
      for (std::size_t i = 0; i < 2; ++i) {
        const double slack = 1e-9 * (1.0 + std::abs(offset(static_cast<int>(i))));
        RC_ASSERT(offset(static_cast<int>(i)) >= o[i].lo - slack);
        RC_ASSERT(offset(static_cast<int>(i)) <= o[i].hi + slack);
      }
      const Vector2<double> rate =
          CalcPathFrameCommandRate<double>(outer, x, plan.speed, mode.curvature, zero, zero);
      for (std::size_t i = 0; i < 2; ++i)
        RC_ASSERT(std::abs(rate(static_cast<int>(i))) <= plan.command_rate_bound[i]);
      const Vector6<double> f = field(x);
      for (std::size_t i = 0; i < 6; ++i)
        RC_ASSERT(std::abs(f(static_cast<int>(i))) <= plan.state_rate_bound[i]);
    }
  });
}

TEST_CASE("Sampled: (4.24) along the loop is the derivative of the command along the flow",
          "[proofs][sampled]") {
  const ClosedLoopInputs plan = SampledPlan(0.004);
  const OuterLoopController<double> outer(plan.outer);
  const InnerLoopController<double> inner(plan.model, plan.inner);
  const Vector2<double> zero = Vector2<double>::Zero();
  for (const ClosedLoopMode& mode : plan.modes) {
    for (int k = 0; k < 6; ++k) {
      std::array<double, 6> w{};
      w[static_cast<std::size_t>(k)] = 1.0;
      const Vector6<double> x = StateAt(mode, w, 0.5 * mode.level());
      const Vector2<double> rate =
          CalcPathFrameCommandRate<double>(outer, x, plan.speed, mode.curvature, zero, zero);
      // The flow of the continuous loop (the command rate is a function of the state: any field
      // with the same e', nu and phi rates gives the same derivative).
      const auto flow = [&](double t) {
        const Vector6<double> f = CalcPathFramePhysicalRates<double>(outer, inner, x, plan.speed,
                                                                     mode.curvature, zero, zero);
        return CalcPathFrameCommand<double>(outer, Vector6<double>(x + t * f), plan.speed, zero,
                                            zero);
      };
      // The target turns with the path: d/dt of the command in {B} at fixed state includes the
      // rotation of d_hat through phi_dot = r - kappa V, which x + t f carries.
      const double e = 1e-6;
      const Vector2<double> numeric = (flow(e) - flow(-e)) / (2.0 * e);
      INFO("mode kappa " << mode.curvature << " direction " << k);
      REQUIRE(rate(0) == Approx(numeric(0)).margin(1e-6));
      REQUIRE(rate(1) == Approx(numeric(1)).epsilon(1e-5).margin(1e-5));
    }
  }
}

TEST_CASE(
    "Sampled: the band enclosure with the hold contains the function at every offset the hold "
    "allows",
    "[proofs][sampled]") {
  const ClosedLoopInputs plan = SampledPlan(0.004);
  const ClosedLoopMode& mode = plan.modes[1];
  const double level_hi = 0.1;
  const double gamma = 0.03;
  rc::prop("containment", [&] {
    const testing::BandBox b = testing::RandomBandBox(mode);
    const Bounds g = ClosedLoopBandEnclosure(plan, 1, gamma, level_hi, b.box);
    const std::array<Bounds, 2> o = ClosedLoopHoldOffsetEnclosure(plan, 1, b.box);
    for (int k = 0; k < 12; ++k) {
      double z2 = 0.0;
      const std::array<double, 6> y = testing::RandomPointIn(b, mode, &z2);
      if (z2 > level_hi) continue;  // cut away by the search: not claimed
      const std::array<double, 2> offset{
          o[0].lo + (o[0].hi - o[0].lo) * (*rc::gen::inRange(0, 1001) / 1000.0),
          o[1].lo + (o[1].hi - o[1].lo) * (*rc::gen::inRange(0, 1001) / 1000.0)};
      const double value = ClosedLoopBandFunction(plan, 1, gamma, y, offset);
      const double slack = 1e-12 * (1.0 + std::abs(value));
      RC_ASSERT(value >= g.lo - slack);
      RC_ASSERT(value <= g.hi + slack);
    }
  });
}

// S1's sampled plan with one mode (the straight), one band and one segment.
ClosedLoopInputs OneSampledBand(double period, double lo, double hi, double rate, long boxes) {
  const ClosedLoopInputs plan = SampledPlan(period);
  ClosedLoopInputs one = plan;
  one.modes = {plan.modes[0]};
  one.modes[0].levels = {lo, hi};
  one.modes[0].rates = {rate};
  one.segments = {{0, 80.0}};
  one.max_boxes = boxes;
  return one;
}

TEST_CASE(
    "Sampled: a band of S1's straight passes at 500 Hz, rechecks and rejects tampering, and does "
    "not pass at 10 Hz",
    "[proofs][sampled]") {
  const Certificate c = CertifyClosedLoop(OneSampledBand(0.002, 0.0003, 0.001, 0.0388, 200000));
  for (const Obligation& o : c.obligations) {
    INFO(o.name << ": " << ToString(o.verdict) << " " << o.detail);
    REQUIRE(o.verdict == Verdict::kPassed);
    REQUIRE(o.margin.lo > 0.0);
  }
  REQUIRE(c.proposition == Proposition::kSampled);
  REQUIRE(c.obligations.size() == 3);  // hold.command_rate, hold.state_rate, the band
  REQUIRE(c.standing() == Standing::kProved);
  REQUIRE(RequireConclusion(c, "period").hi == 0.002);
  const std::string text = FormatCertificateJson(c);
  REQUIRE(text.find("\"proposition\": \"sampled\"") != std::string::npos);
  REQUIRE(testing::RecheckText(text).empty());
  // A flipped digit anywhere in the numbers is caught.
  const testing::TamperOutcome tampered = testing::TamperSpreadDigits(text);
  REQUIRE(tampered.accepted == 0);
  REQUIRE(tampered.changed > 5);
  // Negative control: at 10 Hz S1 loses the track in simulation (docs/sampled.md); the same band
  // must not pass.
  const Certificate slow = CertifyClosedLoop(OneSampledBand(0.1, 0.0003, 0.001, 0.0388, 20000));
  REQUIRE(slow.verdict() != Verdict::kPassed);
  REQUIRE(slow.conclusions.empty());
}

TEST_CASE("Sampled: hold bounds below their enclosures fail the certificate", "[proofs][sampled]") {
  ClosedLoopInputs in = OneSampledBand(0.002, 0.0003, 0.001, 0.0388, 10);
  const ClosedLoopHoldRates rates = EncloseClosedLoopHoldRates(in);
  in.command_rate_bound[1] = 0.9 * rates.command[1];
  const Certificate c = CertifyClosedLoop(in);
  REQUIRE(c.obligations[0].name == "hold.command_rate");
  REQUIRE(c.obligations[0].verdict == Verdict::kFailed);
  REQUIRE(c.verdict() == Verdict::kFailed);
  in = OneSampledBand(0.002, 0.0003, 0.001, 0.0388, 10);
  in.state_rate_bound[5] = 0.9 * rates.state[5];
  const Certificate d = CertifyClosedLoop(in);
  REQUIRE(d.obligations[1].name == "hold.state_rate");
  REQUIRE(d.obligations[1].verdict == Verdict::kFailed);
  REQUIRE(d.conclusions.empty());
}

TEST_CASE("Sampled: bad inputs are refused with the field named", "[proofs][sampled]") {
  ClosedLoopInputs in = OneSampledBand(0.002, 0.0003, 0.001, 0.0388, 10);
  in.period = -0.1;
  REQUIRE_THROWS_WITH(CertifyClosedLoop(in), Catch::Contains("closed_loop.period"));
  in.period = 0.002;
  in.command_rate_bound[0] = 0.0;
  REQUIRE_THROWS_WITH(CertifyClosedLoop(in),
                      Catch::Contains("closed_loop.hold.command_rate_bound[0]"));
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].control_rate = 10.0;
  s.vehicles[0].inner_rate = 100.0;
  checks::ClosedLoopPlanOptions o;
  o.period = 0.1;
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(s, 0, o), Catch::Contains("controller.inner_rate"));
  o.period = 11.0;
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0, o),
                      Catch::Contains("closed_loop.period"));
  // A sampled file without its period is refused by name.
  const Certificate c = CertifyClosedLoop(OneSampledBand(0.002, 0.0003, 0.001, 0.0388, 10));
  Certificate edited = c;
  edited.inputs.erase("period");
  REQUIRE_THROWS_WITH(ClosedLoopInputsFromCertificate(edited, "c.json"),
                      Catch::Contains("inputs.period: missing"));
}

}  // namespace
}  // namespace shoal::proofs
