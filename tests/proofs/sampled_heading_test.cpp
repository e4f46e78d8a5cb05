// The heading/surge law flown at sea, sampled and held (issue 16, part 4; proofs/sampled.md, "The
// heading/surge law"): the jets' branch functions, the validated flow against a 50-digit MPFR
// integration of the core's own model, the sample map against the simulation's 5 Hz steps, S4's
// verdict (each segment's set proved, each switch failed at a certified point), a straight mission
// that passes, rechecks and rejects tampering, the negative control at a period where the
// simulation diverges, and the refusals.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <boost/multiprecision/eigen.hpp>
#include <boost/multiprecision/mpfr.hpp>
#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "checks/sampled/heading_plan.h"
#include "core/control/heading_surge_sample.h"
#include "core/guidance/mission.h"
#include "core/sim/simulation.h"
#include "proofs/interval/jet.h"
#include "proofs/interval/picard_flow.h"
#include "proofs/recheck.h"
#include "proofs/sampled_heading.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

using Mp = boost::multiprecision::number<boost::multiprecision::mpfr_float_backend<50>,
                                         boost::multiprecision::et_off>;
using J = Jet<2>;

// S4's SSV alone, at 5 Hz, with the exact state (no realism), on `segments`.
Scenario TrialLeader(std::vector<SegmentSpec> segments = {}) {
  Scenario s = MakeBuiltinScenario("S4");
  s.vehicles.resize(1);
  s.realism.enabled = false;
  s.vehicles[0].control_rate = 5.0;
  if (!segments.empty()) s.mission.segments = std::move(segments);
  return s;
}

TEST_CASE("SampledHeading: the jets' atan2, max, min and wrap enclose values and derivatives",
          "[proofs][sampled_heading]") {
  rc::prop("at random points of random boxes", [] {
    const double cx = *rc::gen::inRange(-1000, 1000) / 500.0;
    const double cy = *rc::gen::inRange(-1000, 1000) / 500.0;
    const double w = *rc::gen::inRange(1, 200) / 1000.0;
    const double tx = *rc::gen::inRange(-1000, 1000) / 1000.0;
    const double ty = *rc::gen::inRange(-1000, 1000) / 1000.0;
    const J x = J::Variable(Interval(cx - w, cx + w), 0);
    const J y = J::Variable(Interval(cy - w, cy + w), 1);
    const double px = cx + tx * w;
    const double py = cy + ty * w;
    const J a = math::Atan2(y, x);
    const J mx = math::Max(x, y);
    const J mn = math::Min(x, y);
    const J wr = math::WrapToPi(J(x * 2.0));
    if (px * px + py * py > 1e-6) {
      RC_ASSERT(a.v.Contains(std::atan2(py, px)));
      const double r2 = px * px + py * py;
      RC_ASSERT(a.d[0].Contains(-py / r2));
      RC_ASSERT(a.d[1].Contains(px / r2));
    }
    RC_ASSERT(mx.v.Contains(std::max(px, py)));
    RC_ASSERT(mn.v.Contains(std::min(px, py)));
    // The derivative of the branch taken at the point (either one at a tie).
    RC_ASSERT(mx.d[px >= py ? 0 : 1].Contains(1.0));
    RC_ASSERT(mn.d[px <= py ? 0 : 1].Contains(1.0));
    const double wrapped = math::WrapToPi(2.0 * px);
    if (wr.v.IsFinite() && wr.d[0].IsFinite()) {
      // No jump of the wrap inside the box: the value and the slope 2 are enclosed.
      RC_ASSERT(wr.v.Contains(wrapped));
      RC_ASSERT(wr.d[0].Contains(2.0));
    } else {
      // A box across an odd multiple of pi is flagged: entire derivative.
      RC_ASSERT(wr.d[0].lo() == -INFINITY);
    }
  });
}

// The plant under a held tau in MPFR (the core's own field on the 50-digit scalar), RK4 in `steps`.
Vector6<Mp> MpFlow(const Vector6<double>& x0, const Vector2<double>& tau, double h, int steps,
                   std::vector<Vector6<Mp>>* path) {
  const MedusaParameters<Mp> model = MedusaParameters<double>{}.cast<Mp>();
  const Vector2<Mp> t(Mp(tau(0)), Mp(tau(1)));
  const auto f = [&](const Vector6<Mp>& x) {
    return CalcStateDerivative<Mp>(model, x, t, Vector2<Mp>(Mp(0), Mp(0)));
  };
  Vector6<Mp> x;
  for (int i = 0; i < 6; ++i) x(i) = Mp(x0(i));
  const Mp dt = Mp(h) / steps;
  for (int k = 0; k < steps; ++k) {
    const Vector6<Mp> k1 = f(x);
    const Vector6<Mp> k2 = f(Vector6<Mp>(x + k1 * (dt / 2)));
    const Vector6<Mp> k3 = f(Vector6<Mp>(x + k2 * (dt / 2)));
    const Vector6<Mp> k4 = f(Vector6<Mp>(x + k3 * dt));
    x = x + (k1 + k2 * Mp(2) + k3 * Mp(2) + k4) * (dt / 6);
    if (path != nullptr) path->push_back(x);
  }
  return x;
}

bool Holds(const Interval& y, const Mp& x) { return Mp(y.lo()) <= x && x <= Mp(y.hi()); }

TEST_CASE(
    "SampledHeading: the validated flow contains a 50-digit MPFR integration at random states",
    "[proofs][sampled_heading]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const MedusaParameters<double> model;
  for (int trial = 0; trial < 12; ++trial) {
    Vector6<double> x0;
    x0 << 3.0 * unit(rng), 3.0 * unit(rng), 0.5 * unit(rng), 0.3 + 0.3 * unit(rng), 0.1 * unit(rng),
        0.2 * unit(rng);
    const Vector2<double> tau(5.0 * unit(rng), 1.0 * unit(rng));
    const double h = 0.2;
    Vector6<Interval> start;
    for (int i = 0; i < 6; ++i) start(i) = Interval(x0(i));
    const Vector2<Interval> tau_i(Interval(tau(0)), Interval(tau(1)));
    const auto field = [&](const auto& x) {
      using X = typename std::decay_t<decltype(x)>::Scalar;
      const Vector2<X> t(X(tau_i(0)), X(tau_i(1)));
      return CalcStateDerivative<X>(model.cast<X>(), x, t, Vector2<X>(X(0.0), X(0.0)));
    };
    const FlowEnclosure<Interval, 6> flow = EnclosePicardFlow<6>(field, start, h, 64);
    REQUIRE(flow.ok);
    std::vector<Vector6<Mp>> path;
    const Vector6<Mp> end = MpFlow(x0, tau, h, 4000, &path);
    for (int i = 0; i < 6; ++i) {
      INFO("trial " << trial << " state " << i << " enclosure [" << flow.end(i).lo() << ", "
                    << flow.end(i).hi() << "] MPFR " << static_cast<double>(end(i)));
      REQUIRE(Holds(flow.end(i), end(i)));
      REQUIRE(flow.end(i).width() < 1e-6);  // tight: the second-order step
      for (std::size_t k = 0; k < path.size(); k += 400) REQUIRE(Holds(flow.tube(i), path[k](i)));
    }
  }
}

TEST_CASE(
    "SampledHeading: the validated flow on jets contains the flow's derivatives (MPFR differences)",
    "[proofs][sampled_heading]") {
  const MedusaParameters<double> model;
  Vector6<double> x0;
  x0 << 0.5, -0.3, 0.2, 0.35, 0.04, -0.05;
  const Vector2<double> tau(2.0, 0.3);
  const double w = 1e-3;
  using J6 = Jet<6>;
  Eigen::Matrix<J6, 6, 1> start;
  for (int i = 0; i < 6; ++i) start(i) = J6::Variable(Interval(x0(i) - w, x0(i) + w), i);
  const auto field = [&](const auto& x) {
    using X = typename std::decay_t<decltype(x)>::Scalar;
    const Vector2<X> t(X(tau(0)), X(tau(1)));
    return CalcStateDerivative<X>(model.cast<X>(), x, t, Vector2<X>(X(0.0), X(0.0)));
  };
  const FlowEnclosure<J6, 6> flow = EnclosePicardFlow<6>(field, start, 0.2, 128);
  REQUIRE(flow.ok);
  const Mp eps("1e-20");
  for (int j = 0; j < 6; ++j) {
    for (const double t : {-1.0, 0.0, 0.7}) {
      Vector6<double> x = x0;
      x(j) += t * w;
      Vector6<double> a = x;
      // d x(h) / d x0_j at x by a central difference in MPFR (step 1e-20 on the 50-digit scalar).
      Vector6<Mp> plus;
      Vector6<Mp> minus;
      {
        const MedusaParameters<Mp> m = model.cast<Mp>();
        const Vector2<Mp> tm(Mp(tau(0)), Mp(tau(1)));
        const auto f = [&](const Vector6<Mp>& s) {
          return CalcStateDerivative<Mp>(m, s, tm, Vector2<Mp>(Mp(0), Mp(0)));
        };
        for (int side = 0; side < 2; ++side) {
          Vector6<Mp> s;
          for (int i = 0; i < 6; ++i) s(i) = Mp(a(i));
          s(j) += side == 0 ? eps : Mp(-eps);
          const Mp dt = Mp(0.2) / 2000;
          for (int k = 0; k < 2000; ++k) {
            const Vector6<Mp> k1 = f(s);
            const Vector6<Mp> k2 = f(Vector6<Mp>(s + k1 * (dt / 2)));
            const Vector6<Mp> k3 = f(Vector6<Mp>(s + k2 * (dt / 2)));
            const Vector6<Mp> k4 = f(Vector6<Mp>(s + k3 * dt));
            s = s + (k1 + k2 * Mp(2) + k3 * Mp(2) + k4) * (dt / 6);
          }
          (side == 0 ? plus : minus) = s;
        }
      }
      for (int i = 0; i < 6; ++i) {
        const Mp derivative = (plus(i) - minus(i)) / (eps * 2);
        INFO("d x_" << i << "(h) / d x0_" << j << " = " << static_cast<double>(derivative)
                    << " in [" << flow.end(i).d[static_cast<std::size_t>(j)].lo() << ", "
                    << flow.end(i).d[static_cast<std::size_t>(j)].hi() << "]");
        REQUIRE(Holds(flow.end(i).d[static_cast<std::size_t>(j)], derivative));
      }
    }
  }
}

TEST_CASE("SampledHeading: the sample map is the simulation's 5 Hz heading/surge step",
          "[proofs][sampled_heading]") {
  const Scenario s = TrialLeader();
  const SimulationResult r = Simulate(s);
  REQUIRE(!r.diverged);
  const Mission mission(s.mission);
  const HeadingSampledInputs in = checks::PlanSampledHeadingSurge(s, 0);
  const auto col = [&](const char* name) { return r.Column(std::string("SSV/") + name); };
  const std::vector<double>&x = col("x"), &y = col("y"), &psi = col("psi"), &u = col("u"),
        &v = col("v"), &rr = col("r"), &psi_d = col("psi_d"), &u_d = col("u_d"), &ex = col("e_x"),
        &ey = col("e_y");
  REQUIRE(std::abs(r.time[1] - r.time[0] - 0.2) < 1e-12);  // one row per sample
  // The PID's integrals, as the PID forms them at each sample (HeadingPidController).
  std::vector<double> int_psi(r.time.size()), int_u(r.time.size());
  double ip = 0.0, iu = 0.0;
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    ip = std::clamp(ip + math::WrapToPi(psi_d[k] - psi[k]) * 0.2, -in.pid.integral_limit,
                    in.pid.integral_limit);
    iu = std::clamp(iu + (u_d[k] - u[k]) * 0.2, -in.pid.integral_limit, in.pid.integral_limit);
    int_psi[k] = ip;
    int_u[k] = iu;
  }
  const auto sample = [&](std::size_t k) {
    const PathSample<double> t = mission.Evaluate(r.time[k]);
    HeadingSampleState<double> xi;
    xi << ex[k], ey[k], math::WrapToPi(psi[k] - t.chi), u[k], v[k], rr[k],
        math::WrapToPi(psi_d[k - 1] - t.chi), int_psi[k - 1], int_u[k - 1];
    return xi;
  };
  int compared = 0;
  double worst = 0.0;
  for (std::size_t k = 1; k + 1 < r.time.size(); k += 7) {
    const PathSample<double> a = mission.Evaluate(r.time[k]);
    const PathSample<double> b = mission.Evaluate(r.time[k + 1]);
    if (a.segment != b.segment || r.time[k + 1] > mission.duration())
      continue;  // a switch inside the period
    const double kappa = mission.segments()[static_cast<std::size_t>(a.segment)].curvature;
    const HeadingSampleState<double> predicted = HeadingSampleMap(in, sample(k), kappa, 10);
    const HeadingSampleState<double> actual = sample(k + 1);
    for (int i = 0; i < 9; ++i)
      worst = std::max(worst, std::abs(math::WrapToPi(predicted(i) - actual(i))));
    ++compared;
  }
  INFO("largest difference " << worst << " over " << compared << " periods");
  REQUIRE(compared > 100);
  REQUIRE(worst < 1e-9);
}

TEST_CASE(
    "SampledHeading: S4's law at 5 Hz: each segment's set is proved, each switch fails at a "
    "certified point",
    "[proofs][sampled_heading]") {
  const HeadingSampledInputs in = checks::PlanSampledHeadingSurge(TrialLeader(), 0);
  REQUIRE(in.period == 0.2);
  REQUIRE(in.modes.size() == 2);  // the lines and the arc
  const Certificate c = CertifySampledHeadingSurge(in);
  REQUIRE(c.proposition == Proposition::kSampledHeading);
  int entries = 0;
  for (const Obligation& o : c.obligations) {
    INFO(o.name << ": " << ToString(o.verdict) << " " << o.detail);
    if (o.name.rfind("segment", 0) == 0) {
      ++entries;
      // The straight's converged state is far outside the arc's set (and back): a certified point.
      REQUIRE(o.verdict == Verdict::kFailed);
      REQUIRE(o.margin.hi < 0.0);
      REQUIRE(o.detail.find("certified point") != std::string::npos);
    } else {
      REQUIRE(o.verdict == Verdict::kPassed);
      REQUIRE(o.margin.lo > 0.0);
    }
  }
  REQUIRE(entries == 2);
  REQUIRE(c.verdict() == Verdict::kFailed);
  REQUIRE(c.conclusions.empty());
  REQUIRE(c.standing() == Standing::kNone);
}

TEST_CASE("SampledHeading: a straight mission passes, proved, rechecks and rejects tampering",
          "[proofs][sampled_heading]") {
  const HeadingSampledInputs in =
      checks::PlanSampledHeadingSurge(TrialLeader({SegmentSpec::Line(75.0)}), 0);
  const Certificate c = CertifySampledHeadingSurge(in);
  for (const Obligation& o : c.obligations) {
    INFO(o.name << " " << o.detail);
    REQUIRE(o.verdict == Verdict::kPassed);
    REQUIRE(o.margin.lo > 0.0);
  }
  REQUIRE(c.verdict() == Verdict::kPassed);
  REQUIRE(c.standing() == Standing::kProved);
  REQUIRE(RequireConclusion(c, "mode[0].sigma").hi < 1.0);
  REQUIRE(RequireConclusion(c, "bound.thruster_force").hi < in.thrusters.max_forward);
  REQUIRE(RequireConclusion(c, "period").hi == 0.2);
  // The set holds the simulated run once it is in it: every later sample stays there.
  const Scenario s = TrialLeader({SegmentSpec::Line(75.0)});
  const SimulationResult r = Simulate(s);
  const HeadingSampledMode& mode = in.modes[0];
  const Eigen::Matrix<double, 9, 9> U = mode.factor.triangularView<Eigen::Upper>();
  const auto col = [&](const char* name) { return r.Column(std::string("SSV/") + name); };
  const std::vector<double>&psi = col("psi"), &u = col("u"), &v = col("v"), &rr = col("r"),
        &psi_d = col("psi_d"), &u_d = col("u_d"), &ex = col("e_x"), &ey = col("e_y");
  const Mission mission(s.mission);
  double ip = 0.0, iu = 0.0, prev_ip = 0.0, prev_iu = 0.0;
  bool inside = false;
  std::size_t entered = 0;
  for (std::size_t k = 0; k < r.time.size() && r.time[k] < mission.duration() - 0.2; ++k) {
    prev_ip = ip;
    prev_iu = iu;
    ip = std::clamp(ip + math::WrapToPi(psi_d[k] - psi[k]) * 0.2, -in.pid.integral_limit,
                    in.pid.integral_limit);
    iu = std::clamp(iu + (u_d[k] - u[k]) * 0.2, -in.pid.integral_limit, in.pid.integral_limit);
    if (k == 0) continue;
    const double chi = mission.Evaluate(r.time[k]).chi;
    HeadingSampleState<double> xi;
    xi << ex[k], ey[k], math::WrapToPi(psi[k] - chi), u[k], v[k], rr[k],
        math::WrapToPi(psi_d[k - 1] - chi), prev_ip, prev_iu;
    const bool now = (U * (xi - mode.centre)).norm() <= mode.radius;
    if (now && !inside) entered = k;
    REQUIRE((!inside || now));  // once in, never out
    inside = now;
  }
  INFO("entered at t = " << r.time[entered]);
  REQUIRE(inside);  // the run converges into the set (the certificate's convergence, seen)
  // Recheck and tampering.
  const std::string text = FormatCertificateJson(c);
  REQUIRE(text.find("\"proposition\": \"sampled-heading-surge\"") != std::string::npos);
  REQUIRE(testing::RecheckText(text).empty());
  // A flipped digit anywhere in the numbers is caught.
  const testing::TamperOutcome tampered = testing::TamperSpreadDigits(text);
  REQUIRE(tampered.accepted == 0);
  REQUIRE(tampered.changed > 5);
}

TEST_CASE(
    "SampledHeading: at a period where the loop does not settle the certificate does not pass",
    "[proofs][sampled_heading]") {
  // At 3 s (1/3 Hz) the sample map's fixed point on the straight is unstable (spectral radius of
  // its Jacobian 2.15): 1 m off, the run falls into an oscillation of about 0.2 m (the slew limit
  // and the thrusters bound it) instead of settling; at 0.2 s the same start settles (below).
  Scenario s = TrialLeader({SegmentSpec::Line(150.0)});
  s.vehicles[0].control_rate = 1.0 / 3.0;
  s.vehicles[0].initial(0) += 1.0;  // 1 m off the target (the run at the target would stay on it)
  s.duration = 400.0;
  const auto late_error = [](const SimulationResult& r) {
    const std::vector<double>& ex = r.Column("SSV/e_x");
    const std::vector<double>& ey = r.Column("SSV/e_y");
    double late = 0.0;
    for (std::size_t k = 0; k < ex.size(); ++k) {
      if (r.time[k] > 300.0) late = std::max(late, std::hypot(ex[k], ey[k]));
    }
    return late;
  };
  const double slow = late_error(Simulate(s));
  Scenario fast = s;
  fast.vehicles[0].control_rate = 5.0;
  const double settled = late_error(Simulate(fast));
  INFO("max |e| after 300 s: " << slow << " m at 1/3 Hz, " << settled << " m at 5 Hz");
  REQUIRE(slow > 0.05);
  REQUIRE(settled < 1e-3);
  checks::HeadingSampledPlanOptions o;
  o.period = 3.0;
  const Certificate c = CertifySampledHeadingSurge(checks::PlanSampledHeadingSurge(s, 0, o));
  REQUIRE(c.verdict() != Verdict::kPassed);
  REQUIRE(c.conclusions.empty());
}

TEST_CASE(
    "SampledHeading: the planner and the certificate refuse what they do not cover, naming the "
    "field",
    "[proofs][sampled_heading]") {
  Scenario s = TrialLeader();
  Scenario outer = s;
  outer.vehicles[0].controller = ControllerKind::kOuterInner;
  REQUIRE_THROWS_WITH(checks::PlanSampledHeadingSurge(outer, 0),
                      Catch::Contains("vehicles[0].controller.type"));
  Scenario current = s;
  current.current_I = Vector2<double>(0.1, 0.0);
  current.vehicles[0].in_current = true;
  REQUIRE_THROWS_WITH(checks::PlanSampledHeadingSurge(current, 0), Catch::Contains("current"));
  REQUIRE_THROWS_WITH(checks::PlanSampledHeadingSurge(MakeBuiltinScenario("S4"), 1),
                      Catch::Contains("vehicles[1].role"));
  Scenario unsampled = s;
  unsampled.vehicles[0].control_rate = 0.0;
  REQUIRE_THROWS_WITH(checks::PlanSampledHeadingSurge(unsampled, 0),
                      Catch::Contains("vehicles[0].controller.rate"));
  HeadingSampledInputs in = checks::PlanSampledHeadingSurge(s, 0);
  HeadingSampledInputs bad = in;
  bad.modes[0].radius = -1.0;
  REQUIRE_THROWS_WITH(CertifySampledHeadingSurge(bad), Catch::Contains("mode[0].radius"));
  bad = in;
  bad.segments[1].mode = 7;
  REQUIRE_THROWS_WITH(CertifySampledHeadingSurge(bad), Catch::Contains("segment[1].mode"));
  bad = in;
  bad.segments[0].duration =
      0.1;  // shorter than the 0.2 s period: two switches could share a period
  REQUIRE_THROWS_WITH(CertifySampledHeadingSurge(bad), Catch::Contains("segment[0].duration"));
  bad = in;
  bad.period = 0.0;
  REQUIRE_THROWS_WITH(CertifySampledHeadingSurge(bad), Catch::Contains("sampled_heading.period"));
  // The public helpers the planner uses refuse what they cannot evaluate.
  REQUIRE_THROWS_WITH(BoundHeadingSteps(in, 5, 0.01, 0, 1, false),
                      Catch::Contains("sampled_heading.from"));
  REQUIRE_THROWS_WITH(BoundHeadingSteps(in, 0, NAN, 0, 1, false),
                      Catch::Contains("sampled_heading.radius"));
  REQUIRE_THROWS_WITH(HeadingSampleMap(in, in.modes[0].centre, 0.0, 0),
                      Catch::Contains("sampled_heading.rk4_substeps"));
  REQUIRE_THROWS_WITH(HeadingSampleMap(in, in.modes[0].centre, NAN, 10),
                      Catch::Contains("sampled_heading.curvature"));
  // A stray input in a file is named.
  Certificate c = CertifySampledHeadingSurge(in);
  c.inputs["mode[5].radius"] = {1.0, 1.0};
  REQUIRE_THROWS_WITH(HeadingSampledInputsFromCertificate(c, "f.json"),
                      Catch::Contains("stray or missing"));
}

}  // namespace
}  // namespace shoal::proofs
