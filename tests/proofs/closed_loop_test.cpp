// The closed-loop certificate (issue 15, part 2; proofs/closed-loop.md): the second-order interval
// jet it rests on, the physical-coordinates field against the error-coordinates one, a band that
// passes, negative controls that must fail, recheck and tampering, the S1 run against the
// planned sets, and (tagged [.slow]) the whole S1 certificate.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "checks/closed_loop/plan.h"
#include "core/comms/random.h"
#include "core/control/closed_loop.h"
#include "core/guidance/mission.h"
#include "core/sim/simulation.h"
#include "proofs/checker/checker.h"
#include "proofs/closed_loop.h"
#include "proofs/interval/jet2.h"
#include "proofs/recheck.h"
#include "tests/common/band_boxes.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

using J = Jet2<2>;

// One expression through every Jet2 operation, for any scalar.
template <typename T>
T Expression(const T& x, const T& y) {
  using std::abs;
  using std::cos;
  using std::sin;
  using std::sqrt;
  using std::tanh;
  const T a = sin(x) * cos(y) + x * y / (T(2.0) + y * y);
  const T b = sqrt(T(1.5) + x * x) - tanh(y) * abs(x - T(0.3));
  // Unqualified, as the core's VectorTanh calls it: Jet2's own chain rule for a Jet2.
  using math::TanhOverNorm;
  return a * b - TanhOverNorm(x * x + y * y);
}

TEST_CASE("Jet2: box enclosures contain the value, gradient and Hessian at every point of the box",
          "[proofs][closed_loop][jet2]") {
  rc::prop("containment and agreement with central differences", [] {
    const double cx = *rc::gen::inRange(-200, 200) / 100.0;
    const double cy = *rc::gen::inRange(-200, 200) / 100.0;
    const double w = *rc::gen::inRange(1, 100) / 1000.0;
    // Away from the kink of |x - 0.3| so that one branch holds on the box.
    RC_PRE(std::abs(cx - 0.3) > 2.0 * w);
    const Interval bx(cx - w, cx + w);
    const Interval by(cy - w, cy + w);
    const J over = Expression(J::Variable(bx, 0), J::Variable(by, 1));
    for (int k = 0; k < 5; ++k) {
      const double px = cx - w + 2.0 * w * (*rc::gen::inRange(0, 1000) / 1000.0);
      const double py = cy - w + 2.0 * w * (*rc::gen::inRange(0, 1000) / 1000.0);
      const J at = Expression(J::Variable(Interval(px), 0), J::Variable(Interval(py), 1));
      RC_ASSERT(over.v.Contains(at.v));
      for (std::size_t i = 0; i < 2; ++i) RC_ASSERT(over.g[i].Contains(at.g[i]));
      for (std::size_t i = 0; i < 3; ++i) RC_ASSERT(over.h[i].Contains(at.h[i]));
      // The point derivatives are the derivatives: central differences of the double expression.
      const double h = 1e-5;
      const double fx = (Expression(px + h, py) - Expression(px - h, py)) / (2.0 * h);
      const double fy = (Expression(px, py + h) - Expression(px, py - h)) / (2.0 * h);
      const double fxx =
          (Expression(px + h, py) - 2.0 * Expression(px, py) + Expression(px - h, py)) / (h * h);
      const double fxy = (Expression(px + h, py + h) - Expression(px + h, py - h) -
                          Expression(px - h, py + h) + Expression(px - h, py - h)) /
                         (4.0 * h * h);
      RC_ASSERT(std::abs(at.g[0].mid() - fx) < 1e-6);
      RC_ASSERT(std::abs(at.g[1].mid() - fy) < 1e-6);
      RC_ASSERT(std::abs(at.h[static_cast<std::size_t>(HessianIndex(2, 0, 0))].mid() - fxx) < 1e-3);
      RC_ASSERT(std::abs(at.h[static_cast<std::size_t>(HessianIndex(2, 0, 1))].mid() - fxy) < 1e-3);
    }
  });
}

TEST_CASE(
    "Jet2: abs across 0 is enclosed over both branches, the same branch for the box and its centre",
    "[proofs][closed_loop][jet2]") {
  const Interval box(-0.5, 0.25);
  const auto evaluate = [&] {
    CurrentAbsBranches().site = 0;
    const J over = abs(J::Variable(box, 0)) * J::Variable(box, 0);  // |x| x on the box
    CurrentAbsBranches().site = 0;
    const J centre = abs(J::Variable(Interval(box.mid()), 0)) * J::Variable(Interval(box.mid()), 0);
    // The branch's own value at the centre: -x^2 on the -x branch, +x^2 on the +x branch.
    return Interval::Hull(over.v, centre.v);
  };
  const Interval hull = EncloseOverAbsBranches(
      evaluate, [](const Interval& a, const Interval& b) { return Interval::Hull(a, b); });
  // |x| x over [-0.5, 0.25] is [-0.25, 0.0625]; the hull of the branches +-x^2 is [-0.25, 0.25].
  REQUIRE(hull.Contains(Interval(-0.25, 0.0625)));
  REQUIRE(hull.hi() >= 0.25);
  // Outside EncloseOverAbsBranches a straddling abs is flagged, never silently smooth.
  CurrentAbsBranches() = AbsBranches{};
  (void)abs(J::Variable(box, 0));
  REQUIRE(CurrentAbsBranches().unexpected);
  CurrentAbsBranches() = AbsBranches{};
}

TEST_CASE("Jet2: the recording pass counts as the all +x choice only when it took that branch",
          "[proofs][closed_loop][jet2]") {
  const Interval box(-0.5, 0.25);  // its centre, -0.125, is on the -x side
  const auto hull = [](const Interval& a, const Interval& b) { return Interval::Hull(a, b); };
  for (const bool box_first : {true, false}) {
    INFO("box evaluated first: " << box_first);
    int evaluations = 0;
    const auto evaluate = [&] {
      ++evaluations;
      double box_slope = 0.0;
      double centre_slope = 0.0;
      for (int k = 0; k < 2; ++k) {
        const bool is_box = (k == 0) == box_first;
        CurrentAbsBranches().site = 0;
        const J a = abs(J::Variable(is_box ? box : Interval(box.mid()), 0));
        (is_box ? box_slope : centre_slope) = a.g[0].mid();  // +1 on the +x branch, -1 on -x
      }
      // 1 marks an evaluation whose box and centre took different branches: never to be kept.
      return Interval(box_slope == centre_slope ? 0.0 : 1.0);
    };
    const Interval out = EncloseOverAbsBranches(evaluate, hull);
    REQUIRE(out.hi() == 0.0);
    // Box first: the centre follows the recorded site, so the recording is the +x choice and only
    // the -x choice is evaluated again. Centre first: it took -x on its own, so both choices are.
    REQUIRE(evaluations == (box_first ? 2 : 3));
  }
  CurrentAbsBranches() = AbsBranches{};
}

TEST_CASE("CalcPathFramePhysicalRates is CalcPathFrameRates in the vehicle's own velocities",
          "[proofs][closed_loop]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const VehicleConfig& v = s.vehicles[0];
  const OuterLoopController<double> outer(v.outer);
  const InnerLoopController<double> inner(v.model, v.inner);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    // x~ = [e'_x, e'_y, u~, v, r~, phi]
    Vector6<double> tilde;
    tilde << 2.0 * unit(rng), 2.0 * unit(rng), 0.3 * unit(rng), 0.2 * unit(rng), 0.5 * unit(rng),
        0.8 * unit(rng);
    const double kappa = k % 3 == 0 ? 0.0 : 0.1 * unit(rng);
    const Vector2<double> zero = Vector2<double>::Zero();
    const Vector6<double> f_tilde =
        CalcPathFrameRates<double>(outer, inner, tilde, s.mission.speed, kappa, zero, zero);
    // The command at the state, from CalcClosedLoopRates's d_hat_B = R(phi)^T [V, 0].
    const double c = std::cos(tilde(5));
    const double sn = std::sin(tilde(5));
    const Vector2<double> d_B(c * s.mission.speed, -sn * s.mission.speed);
    const double lateral =
        kappa * s.mission.speed * s.mission.speed;  // R(psi)^T d_dot = R(phi)^T [0, kappa V^2]
    const ClosedLoopRates<double> rates =
        CalcClosedLoopRates<double>(outer, inner, tilde.head<2>(), tilde.segment<3>(2), d_B, zero,
                                    Vector2<double>(sn * lateral, c * lateral));
    Vector6<double> x;
    x << tilde(0), tilde(1), tilde(2) + rates.command(0), tilde(3), tilde(5),
        tilde(4) + rates.command(1);
    const Vector6<double> f =
        CalcPathFramePhysicalRates<double>(outer, inner, x, s.mission.speed, kappa, zero, zero);
    INFO("state " << k);
    REQUIRE(f(0) == Approx(f_tilde(0)).margin(1e-12));
    REQUIRE(f(1) == Approx(f_tilde(1)).margin(1e-12));
    REQUIRE(f(3) == Approx(f_tilde(3)).margin(1e-12));
    REQUIRE(f(4) == Approx(f_tilde(5)).margin(1e-12));
    // u = u~ + u_d, so u_dot = u~_dot + u_d_dot (4.24); likewise r.
    REQUIRE(f(2) == Approx(f_tilde(2) + rates.command_rate(0)).margin(1e-9));
    REQUIRE(f(5) == Approx(f_tilde(4) + rates.command_rate(1)).margin(1e-9));
  }
}

// The enclosure the band search decides on holds the function it claims: random boxes around S1's
// straight equilibrium (some across v = 0, u = 0 or r = 0), the double function at random points
// of each box inside the ball must lie in the enclosure. A check that can fail, unlike "a band
// passes".
TEST_CASE("ClosedLoop: the band enclosure contains the function at every sampled point of its box",
          "[proofs][closed_loop]") {
  const ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  const ClosedLoopMode& mode = plan.modes[0];
  const double level_hi = 0.1;
  const double gamma = 0.03;
  rc::prop("containment", [&] {
    const testing::BandBox b = testing::RandomBandBox(mode);
    const Bounds g = ClosedLoopBandEnclosure(plan, 0, gamma, level_hi, b.box);
    for (int k = 0; k < 12; ++k) {
      double z2 = 0.0;
      const std::array<double, 6> y = testing::RandomPointIn(b, mode, &z2);
      if (z2 > level_hi) continue;  // cut away by the search: not claimed
      const double value = ClosedLoopBandFunction(plan, 0, gamma, y);
      const double slack = 1e-12 * (1.0 + std::abs(value));
      RC_ASSERT(value >= g.lo - slack);
      RC_ASSERT(value <= g.hi + slack);
    }
  });
}

// The search's centre test evaluates g at a point (PointValue): a point's state is a thin interval
// (back substitution), so where v = 0 the sway drag's |v| sees an argument across 0. Its
// enclosure must still hold the function, within a box's enclosure around it, and take both
// branches (a straddle left to the natural +x would flag `unexpected` and could miss |v|).
TEST_CASE("ClosedLoop: a point's enclosure holds the function, also where v is 0",
          "[proofs][closed_loop]") {
  const ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  const ClosedLoopMode& mode = plan.modes[0];
  const double level_hi = 0.1;
  const double gamma = 0.03;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Matrix<double, 6, 6> U = mode.factor;
  for (int k = 0; k < 60; ++k) {
    // A state near the centre with v exactly 0 (every third one left free), in y = [z_0..z_4, r].
    Eigen::Matrix<double, 6, 1> x = mode.centre;
    for (int i = 0; i < 6; ++i) x(i) += 0.05 * unit(rng);
    if (k % 3 != 0) x(3) = 0.0;
    const Eigen::Matrix<double, 6, 1> z = U * (x - mode.centre);
    if (z.squaredNorm() > 0.5 * level_hi) continue;  // inside the ball, with room for `around`
    std::array<double, 6> y{};
    std::array<Bounds, 6> point{};
    std::array<Bounds, 6> around{};
    for (std::size_t d = 0; d < 6; ++d) {
      y[d] = d < 5 ? z(static_cast<int>(d)) : x(5);
      point[d] = {y[d], y[d]};
      around[d] = {y[d] - 1e-6, y[d] + 1e-6};
    }
    INFO("k = " << k);
    CurrentAbsBranches() = AbsBranches{};
    const Bounds g = ClosedLoopBandEnclosure(plan, 0, gamma, level_hi, point);
    REQUIRE_FALSE(CurrentAbsBranches().unexpected);
    const double value = ClosedLoopBandFunction(plan, 0, gamma, y);
    const double slack = 1e-12 * (1.0 + std::abs(value));
    REQUIRE(value >= g.lo - slack);
    REQUIRE(value <= g.hi + slack);
    const Bounds wide = ClosedLoopBandEnclosure(plan, 0, gamma, level_hi, around);
    REQUIRE(wide.lo <= g.lo);
    REQUIRE(g.hi <= wide.hi);
  }
  CurrentAbsBranches() = AbsBranches{};
}

TEST_CASE(
    "ClosedLoop: with a current and an estimate error the band enclosure holds every input value "
    "in their bounds",
    "[proofs][closed_loop]") {
  ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  plan.current = 0.05;
  plan.d_tilde = 0.02;
  const ClosedLoopMode& mode =
      plan.modes[1];  // an arc: the current's path-frame components turn there
  const double level_hi = 0.1;
  const double gamma = 0.03;
  rc::prop("containment", [&] {
    const testing::BandBox b = testing::RandomBandBox(mode);
    const Bounds g = ClosedLoopBandEnclosure(plan, 1, gamma, level_hi, b.box);
    for (int k = 0; k < 12; ++k) {
      double z2 = 0.0;
      const std::array<double, 6> y = testing::RandomPointIn(b, mode, &z2);
      if (z2 > level_hi) continue;
      const double a = *rc::gen::inRange(-1000, 1001) / 1000.0;
      const double c = *rc::gen::inRange(-1000, 1001) / 1000.0;
      const double angle = *rc::gen::inRange(0, 6284) / 1000.0;
      const std::array<double, 4> inputs{
          plan.current * a * std::cos(angle), plan.current * a * std::sin(angle),
          plan.d_tilde * c * std::sin(angle), plan.d_tilde * c * std::cos(angle)};
      const double value = ClosedLoopBandFunction(plan, 1, gamma, y, {}, inputs);
      const double slack = 1e-12 * (1.0 + std::abs(value));
      RC_ASSERT(value >= g.lo - slack);
      RC_ASSERT(value <= g.hi + slack);
    }
  });
}

// S1's plan with one mode (the straight), one band and one segment: a certificate of seconds.
ClosedLoopInputs OneBand(double lo, double hi, double rate, long boxes) {
  const ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  ClosedLoopInputs one = plan;
  one.modes = {plan.modes[0]};
  one.modes[0].levels = {lo, hi};
  one.modes[0].rates = {rate};
  one.segments = {{0, 80.0}};
  one.max_boxes = boxes;
  return one;
}

TEST_CASE(
    "ClosedLoop: with thrusters the forces on the set are proved inside their limits, and a limit "
    "below them is not",
    "[proofs][closed_loop]") {
  ClosedLoopInputs in = OneBand(0.0003, 0.001, 0.0388, 100000);
  in.thrusters.enabled = true;  // the MEDUSA's 21.6 N a thruster (core/model/thrusters.h)
  const Certificate c = CertifyClosedLoop(in);
  REQUIRE(c.obligations.front().name == "thrusters");
  INFO("forces " << ToString(c.obligations.front().enclosure));
  REQUIRE(c.obligations.front().verdict == Verdict::kPassed);
  REQUIRE(c.obligations.front().margin.lo > 0.0);
  REQUIRE(c.verdict() == Verdict::kPassed);
  const Bounds& bound = RequireConclusion(c, "bound.thruster_force");
  REQUIRE(bound.hi < in.thrusters.max_forward);
  // S1's straight at 0.5 m/s needs about 3.2 N a thruster (the drag of Table 3.2): the forces'
  // enclosure holds it.
  REQUIRE(c.obligations.front().enclosure.hi > 3.0);
  REQUIRE(c.assumptions[0].find("proved unsaturated") != std::string::npos);
  const RecheckResult again =
      RecheckCertificate(ParseCertificateJson(FormatCertificateJson(c), "t.json"), "t.json");
  INFO((again.mismatches.empty() ? std::string() : again.mismatches.front()));
  REQUIRE(again.ok);
  // Negative control: a 2 N limit is below what the straight needs; never passed.
  in.thrusters.max_forward = 2.0;
  const Certificate weak = CertifyClosedLoop(in);
  REQUIRE(weak.obligations.front().verdict != Verdict::kPassed);
  REQUIRE(weak.verdict() != Verdict::kPassed);
  REQUIRE(weak.conclusions.empty());
  // Without thrusters nothing changes: no obligation, no input, the unsaturated plant assumed.
  const Certificate plain = CertifyClosedLoop(OneBand(0.0003, 0.001, 0.0388, 100000));
  REQUIRE(plain.inputs.count("thrusters.arm") == 0);
  REQUIRE(plain.assumptions[0].find("without actuator saturation") != std::string::npos);
}

TEST_CASE(
    "ClosedLoop: the |e'| bound is the e' rows' spectral norm, attained on the straight's set, and "
    "|e|, |u~|, |r~| and the inner set's |e| hold at every sampled point",
    "[proofs][closed_loop]") {
  const ClosedLoopInputs in = OneBand(0.0003, 0.001, 0.0388, 100000);
  const Certificate c = CertifyClosedLoop(in);
  REQUIRE(c.verdict() == Verdict::kPassed);
  const ClosedLoopMode& mode = in.modes[0];
  const double level = mode.levels.back();
  const double bound = RequireConclusion(c, "bound.e_prime").hi;
  const double bound_e = RequireConclusion(c, "bound.e").hi;
  const Eigen::Matrix<double, 6, 6> inv = mode.factor.inverse();
  const Eigen::Matrix<double, 2, 6> rows = inv.topRows<2>();
  // The inner-loop errors against the command at the state, and |e| in the inner set.
  const double bound_u = RequireConclusion(c, "bound.u_tilde").hi;
  const double bound_r = RequireConclusion(c, "bound.r_tilde").hi;
  const double bound_e_inner = RequireConclusion(c, "mode[0].bound.e_inner").hi;
  // One mode: its own set's bounds are the union's.
  REQUIRE(RequireConclusion(c, "mode[0].bound.e_prime").hi == bound);
  REQUIRE(RequireConclusion(c, "mode[0].bound.e").hi == bound_e);
  const OuterLoopController<double> outer(in.outer);
  const Vector2<double> zero(0.0, 0.0);
  double most = 0.0;
  double most_u = 0.0;
  double most_r = 0.0;
  const auto visit = [&](const Eigen::Matrix<double, 6, 1>& w) {
    const Vector6<double> x = mode.centre + inv * (std::sqrt(level) * w.normalized());
    REQUIRE(ClosedLoopLyapunov(in, 0, x) == Approx(level).epsilon(1e-9));
    const double e_prime = std::hypot(x(0), x(1));
    INFO("|e'| " << e_prime << " |e| " << std::hypot(x(0) + in.outer.delta, x(1)));
    REQUIRE(e_prime <= bound);
    REQUIRE(std::hypot(x(0) + in.outer.delta, x(1)) <= bound_e);
    most = std::fmax(most, e_prime);
    const Vector2<double> command = CalcPathFrameCommand<double>(outer, x, in.speed, zero, zero);
    most_u = std::fmax(most_u, std::abs(x(2) - command(0)));
    most_r = std::fmax(most_r, std::abs(x(5) - command(1)));
    REQUIRE(most_u <= bound_u);
    REQUIRE(most_r <= bound_r);
    const Vector6<double> inner =
        mode.centre + inv * (std::sqrt(mode.levels.front()) * w.normalized());
    REQUIRE(std::hypot(inner(0) + in.outer.delta, inner(1)) <= bound_e_inner);
  };
  // Where the e' rows of U^-1 stretch most (their first right singular vector), and around.
  const Eigen::JacobiSVD<Eigen::Matrix<double, 2, 6>> svd(rows, Eigen::ComputeFullV);
  visit(svd.matrixV().col(0));
  visit(-svd.matrixV().col(0));
  Random rng(7);
  for (int k = 0; k < 2000; ++k) {
    Eigen::Matrix<double, 6, 1> w;
    for (int i = 0; i < 6; ++i) w(i) = rng.Normal();
    visit(w);
  }
  // The straight's centre has e' = 0 (to rounding), so the bound |centre_e'| + |rows|_2
  // sqrt(level) is attained; the Frobenius norm it replaced is not.
  const double centre = std::hypot(mode.centre(0), mode.centre(1));
  INFO("bound " << bound << ", attained " << most << ", Frobenius "
                << rows.norm() * std::sqrt(level));
  REQUIRE(centre < 1e-12);
  REQUIRE(most >= bound * (1.0 - 1e-9) - 2.0 * centre);
  REQUIRE(bound < rows.norm() * std::sqrt(level) * (1.0 - 1e-3));
  // The cover's enclosures of the inner-loop errors are sound, and not far above what the set's
  // boundary reaches (0.87 and 0.56 of the bounds when written).
  INFO("|u~| " << most_u << " <= " << bound_u << ", |r~| " << most_r << " <= " << bound_r);
  REQUIRE(most_u > 0.5 * bound_u);
  REQUIRE(most_r > 0.5 * bound_r);
}

TEST_CASE(
    "ClosedLoop: a current is an input: 0.1 mm/s passes a band of S1's straight, 10 mm/s does not",
    "[proofs][closed_loop]") {
  // The plan's rates leave little slack: the band [0.012, 0.03] at rate 0.03 decreases by about
  // 5e-4 at its inner level, and a current of 0.01 m/s moves V_dot by more (proofs/closed-loop.md).
  ClosedLoopInputs in = OneBand(0.012, 0.03, 0.03, 200000);
  in.current = 1e-4;
  const Certificate small = CertifyClosedLoop(in);
  INFO(small.obligations.back().detail);
  REQUIRE(small.verdict() == Verdict::kPassed);
  REQUIRE(small.standing() == Standing::kProved);
  REQUIRE(small.inputs.at("bound.current").hi == 1e-4);
  REQUIRE(small.provenance.at("bound.current").source == Source::kExogenous);
  const RecheckResult again =
      RecheckCertificate(ParseCertificateJson(FormatCertificateJson(small), "c.json"), "c.json");
  REQUIRE(again.ok);
  in.current = 0.01;
  in.max_boxes = 20000;
  const Certificate large = CertifyClosedLoop(in);
  REQUIRE(large.verdict() != Verdict::kPassed);
  REQUIRE(large.conclusions.empty());
  // The planner takes the scenario's current as the bound, and a target-velocity d source's error.
  Scenario s = MakeBuiltinScenario("S1");
  s.current_I = Vector2<double>(0.03, -0.04);
  s.vehicles[0].in_current = true;
  s.vehicles[0].disturbance = DisturbanceSource::kTargetVelocity;
  const ClosedLoopInputs planned = checks::PlanClosedLoop(s, 0);
  REQUIRE(std::abs(planned.current - 0.05) < 1e-15);
  REQUIRE(std::abs(planned.d_tilde - 0.05) < 1e-15);
  s.vehicles[0].disturbance = DisturbanceSource::kExact;
  REQUIRE(checks::PlanClosedLoop(s, 0).d_tilde == 0.0);
}

TEST_CASE(
    "ClosedLoop: a band of S1's straight passes, and the certificate rechecks and rejects "
    "tampering",
    "[proofs][closed_loop]") {
  const Certificate c = CertifyClosedLoop(OneBand(0.0003, 0.001, 0.0388, 100000));
  INFO(c.obligations[0].detail);
  REQUIRE(c.verdict() == Verdict::kPassed);
  REQUIRE(c.obligations.size() == 1);
  REQUIRE(c.obligations[0].margin.lo > 0.0);
  REQUIRE(c.proposition == Proposition::kClosedLoop);
  // Its only hypotheses are exogenous: a proved standing, not a conditional one.
  REQUIRE(c.standing() == Standing::kProved);
  REQUIRE(RequireConclusion(c, "bound.e_prime").hi > 0.0);
  REQUIRE(RequireConclusion(c, "bound.e_prime").hi < 0.2);
  REQUIRE(RequireConclusion(c, "range.u").lo > 0.0);
  const std::string text = FormatCertificateJson(c);
  REQUIRE(testing::RecheckText(text).empty());
  REQUIRE(text.find("\"verdict\": \"passed\"") != std::string::npos);
  // A flipped digit anywhere in the numbers is caught.
  const testing::TamperOutcome tampered = testing::TamperSpreadDigits(text);
  REQUIRE(tampered.accepted == 0);
  REQUIRE(tampered.changed > 5);
}

TEST_CASE("ClosedLoop: the bands on two threads give the same certificate as on one",
          "[proofs][closed_loop]") {
  ClosedLoopInputs in = OneBand(0.0003, 0.001, 0.0388, 100000);
  in.modes[0].levels = {0.0003, 0.0006, 0.001};
  in.modes[0].rates = {0.0388, 0.0388};
  in.threads = 1;
  const std::string one = FormatCertificateJson(CertifyClosedLoop(in));
  in.threads = 2;
  const std::string two = FormatCertificateJson(CertifyClosedLoop(in));
  REQUIRE(one == two);
  REQUIRE(one.find("\"verdict\": \"passed\"") != std::string::npos);
  in.threads = 0;
  REQUIRE_THROWS_WITH(CertifyClosedLoop(in), Catch::Contains("closed_loop.threads"));
}

TEST_CASE("ClosedLoop: negative controls fail or stay inconclusive, never pass",
          "[proofs][closed_loop]") {
  // A level past the largest invariant one (about 0.13 for S1's straight): V increases somewhere
  // on {V = 0.2} (the planner's ascent finds V_dot / V = +0.1 there), so the band cannot pass.
  const ClosedLoopInputs past = OneBand(0.15, 0.2, 0.001, 20000);
  REQUIRE(checks::MaxRelativeRate(past, 0, 0.2, 48) > 0.0);
  const Certificate big = CertifyClosedLoop(past);
  REQUIRE(big.verdict() != Verdict::kPassed);
  REQUIRE(big.conclusions.empty());
  // A rate far above the loop's decay (0.078 1/s at small levels) on a band that passes at 0.0388.
  const Certificate fast = CertifyClosedLoop(OneBand(0.0003, 0.001, 0.3, 20000));
  REQUIRE(fast.verdict() != Verdict::kPassed);
  REQUIRE(fast.conclusions.empty());
  // A segment too short for the entry time fails its dwell.
  ClosedLoopInputs two = OneBand(0.0003, 0.001, 0.0388, 100000);
  two.modes[0].levels = {0.0001, 0.0003, 0.001};
  two.modes[0].rates = {0.0388, 0.0388};
  two.segments = {{0, 20.0}, {0, 80.0}};
  const Certificate dwell = CertifyClosedLoop(two);
  const auto it = std::find_if(dwell.obligations.begin(), dwell.obligations.end(),
                               [](const Obligation& o) { return o.name == "segment[0].dwell"; });
  REQUIRE(it != dwell.obligations.end());
  REQUIRE(it->verdict == Verdict::kFailed);  // ln(10) / 0.0388 = 59 s > 20 s
  REQUIRE(dwell.verdict() == Verdict::kFailed);
}

TEST_CASE("ClosedLoop: bad inputs and unsupported vehicles are refused with the field named",
          "[proofs][closed_loop]") {
  ClosedLoopInputs bad = OneBand(0.0003, 0.001, 0.0388, 10);
  bad.modes[0].levels = {0.001, 0.0003};
  REQUIRE_THROWS_WITH(CertifyClosedLoop(bad), Catch::Contains("closed_loop.mode[0].level[1]"));
  bad = OneBand(0.0003, 0.001, 0.0388, 10);
  bad.segments = {{3, 10.0}};
  REQUIRE_THROWS_WITH(CertifyClosedLoop(bad), Catch::Contains("closed_loop.segment[0].mode"));
  Scenario s = MakeBuiltinScenario("S1");
  s.vehicles[0].disturbance = DisturbanceSource::kZero;
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(s, 0),
                      Catch::Contains("vehicles[0].controller.disturbance"));
  bad = OneBand(0.0003, 0.001, 0.0388, 10);
  bad.current = 0.6;  // above the speed
  REQUIRE_THROWS_WITH(CertifyClosedLoop(bad), Catch::Contains("closed_loop.bound.current"));
  bad = OneBand(0.0003, 0.001, 0.0388, 10);
  bad.d_tilde = -0.1;
  REQUIRE_THROWS_WITH(CertifyClosedLoop(bad), Catch::Contains("closed_loop.bound.d_tilde"));
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(MakeBuiltinScenario("S2"), 1),
                      Catch::Contains("role"));
  Scenario sampled = MakeBuiltinScenario("S1");
  sampled.vehicles[0].control_rate = 10.0;
  REQUIRE_THROWS_WITH(checks::PlanClosedLoop(sampled, 0), Catch::Contains("controller.rate"));
}

// The run against the planned sets (double): once S1's state is in its segment's set at a segment
// start, it stays in the sets for the rest of the mission and is in the inner set at every switch,
// as the certificate claims. A check that can fail: it reads the simulation, not the proof.
TEST_CASE("ClosedLoop: S1's run stays in the planned sets from the first segment start inside them",
          "[proofs][closed_loop]") {
  const Scenario s = MakeBuiltinScenario("S1");
  const ClosedLoopInputs plan = checks::PlanClosedLoop(s, 0);
  const SimulationResult r = Simulate(s);
  const Mission mission(s.mission);
  const std::string v = s.vehicles[0].name + "/";
  const double delta = s.vehicles[0].outer.delta;
  const auto& t = r.time;
  const auto& ex = r.Column(v + "e_x");
  const auto& ey = r.Column(v + "e_y");
  const auto& psi = r.Column(v + "psi");
  const auto& u = r.Column(v + "u");
  const auto& vv = r.Column(v + "v");
  const auto& rr = r.Column(v + "r");
  const auto& segment = r.Column(v + "segment");
  const double end =
      mission.segments().back().s_start / mission.speed() + plan.segments.back().duration;
  int entered = -1;
  int checked_switches = 0;
  int previous = -1;
  double worst = 0.0;
  for (std::size_t k = 0; k < t.size() && t[k] < end - 1e-9; ++k) {
    const int seg = static_cast<int>(segment[k]);
    const bool first_row = seg != previous;
    previous = seg;
    const int mode = plan.segments[static_cast<std::size_t>(seg)].mode;
    Vector6<double> x;
    x << ex[k] - delta, ey[k], u[k], vv[k], math::WrapToPi(psi[k] - mission.Evaluate(t[k]).chi),
        rr[k];
    const double V = ClosedLoopLyapunov(plan, mode, x);
    const double start =
        mission.segments()[static_cast<std::size_t>(seg)].s_start / mission.speed();
    if (entered < 0 && first_row && V <= plan.modes[static_cast<std::size_t>(mode)].level())
      entered = seg;
    if (entered >= 0 && seg >= entered) {
      worst = std::max(worst, V / plan.modes[static_cast<std::size_t>(mode)].level());
      // Just before the next switch: in the inner set.
      const double next = start + plan.segments[static_cast<std::size_t>(seg)].duration;
      if (seg + 1 < static_cast<int>(plan.segments.size()) && next - t[k] < 0.15 &&
          next - t[k] > 0.0) {
        REQUIRE(V <= plan.modes[static_cast<std::size_t>(mode)].level_inner());
        ++checked_switches;
      }
    }
  }
  INFO("entered at segment " << entered << ", max V / level " << worst);
  REQUIRE(entered == 1);  // S1 starts 10 m off (outside) and is inside by the first switch (80 s)
  REQUIRE(worst <= 1.0);
  REQUIRE(checked_switches >= 3);
}

TEST_CASE("ClosedLoop: S1's whole loop on its mission is certified (minutes)",
          "[proofs][closed_loop][.slow]") {
  const ClosedLoopInputs plan = checks::PlanClosedLoop(MakeBuiltinScenario("S1"), 0);
  const Certificate c = CertifyClosedLoop(plan);
  for (const Obligation& o : c.obligations) {
    INFO(o.name << ": " << ToString(o.verdict) << " " << o.detail);
    REQUIRE(o.verdict == Verdict::kPassed);
  }
  REQUIRE(c.standing() == Standing::kProved);
  REQUIRE(
      RecheckCertificate(ParseCertificateJson(FormatCertificateJson(c), "s1.json"), "s1.json").ok);
  // And by the independent checker (proofs/checker, MPFI): every band's split tree.
  REQUIRE(c.trees.size() == 12);
  const checker::CheckResult independent =
      checker::CheckClosedLoopCertificate(FormatCertificateJson(c), 2);
  INFO((independent.failures.empty() ? std::string() : independent.failures.front()));
  REQUIRE(independent.ok);
}

}  // namespace
}  // namespace shoal::proofs
