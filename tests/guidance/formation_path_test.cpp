#include "core/guidance/formation_path.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <type_traits>
#include <vector>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"
#include "core/guidance/mission.h"
#include "tests/common/allocation_counter.h"
#include "tests/common/test_helpers.h"

namespace shoal {
namespace {

using testing::Partial;

constexpr double kDt = 0.01;  // 100 Hz broadcasts

// ---------------------------------------------------------------------------------------------
// Independent references

// Adaptive Simpson quadrature (Lyness), started on 16 panels so that an oscillating integrand
// cannot fool the first error estimate.
double SimpsonStep(const std::function<double(double)>& f, double a, double b, double fa, double fm,
                   double fb, double whole, double tol, int depth) {
  const double m = 0.5 * (a + b);
  const double lm = 0.5 * (a + m);
  const double rm = 0.5 * (m + b);
  const double flm = f(lm);
  const double frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
  const double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
  const double delta = left + right - whole;
  if (depth <= 0 || std::abs(delta) <= 15.0 * tol) return left + right + delta / 15.0;
  return SimpsonStep(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1) +
         SimpsonStep(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1);
}

double AdaptiveSimpson(const std::function<double(double)>& f, double a, double b, double tol) {
  constexpr int kPanels = 16;
  double sum = 0.0;
  for (int i = 0; i < kPanels; ++i) {
    const double lo = a + (b - a) * i / kPanels;
    const double hi = a + (b - a) * (i + 1) / kPanels;
    const double flo = f(lo);
    const double fmid = f(0.5 * (lo + hi));
    const double fhi = f(hi);
    const double whole = (hi - lo) / 6.0 * (flo + 4.0 * fmid + fhi);
    sum += SimpsonStep(f, lo, hi, flo, fmid, fhi, whole, tol / kPanels, 40);
  }
  return sum;
}

// Int_0^T R(chi_L - w_L t) [V_L, 0] dt, T = dx / V_L, by quadrature.
Vector2<double> QuadratureChord(double V, double chi, double w, double dx) {
  const double T = dx / V;
  const double tol = 1e-13 * std::max(1.0, dx);
  return Vector2<double>(
      AdaptiveSimpson([&](double t) { return V * std::cos(chi - w * t); }, 0.0, T, tol),
      AdaptiveSimpson([&](double t) { return V * std::sin(chi - w * t); }, 0.0, T, tol));
}

// d sinc / dx, by the closed form in long double (|x| >= 1e-3) or its series.
double SincDerivative(double x) {
  if (std::abs(x) < 1e-3) return -x / 3.0 + x * x * x / 30.0;
  const long double xl = x;
  return static_cast<double>((std::cos(xl) - std::sin(xl) / xl) / xl);
}

Vector2<double> Right(double chi) { return Vector2<double>(-std::sin(chi), std::cos(chi)); }
Vector2<double> Along(double chi) { return Vector2<double>(std::cos(chi), std::sin(chi)); }

// The point dx back along the mission by arc length and dy to its right, its course and the
// path curvature there. Before the start the path is the first course extended backwards.
struct ExactTarget {
  Vector2<double> pd_I;
  double chi;
  double kappa;
  int segment;  // -1 on the backward extension
};
ExactTarget CalcExactTarget(const Mission& mission, double s, double dy) {
  if (s < 0.0) {
    const double chi0 = mission.spec().course;
    return {mission.spec().start_I + Along(chi0) * s + Right(chi0) * dy, chi0, 0.0, -1};
  }
  const PathSample<double> q = mission.EvaluateAtArcLength(s);
  return {q.pd_I + Right(q.chi) * dy, q.chi, mission.segments()[q.segment].curvature, q.segment};
}

// A follower anywhere: the generator must not depend on where it is.
struct Follower {
  Vector2<double> p_I;
  double psi;
};
Follower RandomFollower(std::mt19937& rng, const Vector2<double>& pL_I) {
  std::uniform_real_distribution<double> offset(-50.0, 50.0);
  std::uniform_real_distribution<double> heading(-math::kPi, math::kPi);
  return {pL_I + Vector2<double>(offset(rng), offset(rng)), heading(rng)};
}
Vector2<double> Usbl(const Follower& f, const Vector2<double>& pL_I) {
  return Rotation(f.psi).transpose() * (pL_I - f.p_I);
}

// Drives a leader exactly along `mission` at 100 Hz, feeds its broadcasts to a generator and
// compares the generator's target with the exact one at every broadcast.
struct MissionRun {
  double max_position_error{0.0};  // |pL + offset_I - exact|
  double max_error_from_e{0.0};    // |p - R(psi) e - exact|
  double max_course_error{0.0};    // |chi_target - exact chi| (mod 2 pi)
  double max_velocity_error{0.0};  // |pd_dot - R(chi)[V (1 - kappa dy), 0]| away from joins
  double max_fd_error{0.0};        // |pd_dot - central difference of pd| away from joins
  double max_step{0.0};            // max |pd_k - pd_{k-1}|
  int big_steps{0};                // steps with |pd_k - pd_{k-1}| > 0.1 m
  int skipped_fd{0};               // central differences skipped next to a join
  std::size_t max_pieces{0};
  bool truncated{false};
  long ignored{0};
  bool finite{true};
};

MissionRun RunMission(const Mission& mission, double dx, double dy, const Strategy3Options& options,
                      unsigned seed) {
  Strategy3PathGenerator generator(dx, dy, options);
  std::mt19937 rng(seed);
  MissionRun run;
  const int steps = static_cast<int>(std::floor(mission.duration() / kDt));
  std::vector<Vector2<double>> pd(steps + 1);
  std::vector<Vector2<double>> pd_dot(steps + 1);
  std::vector<int> segment(steps + 1);
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kDt;
    const PathSample<double> leader = mission.Evaluate(t);
    generator.AddBroadcast(t, LeaderBroadcast<double>{mission.speed(), leader.chi, leader.chi_dot});
    const Follower follower = RandomFollower(rng, leader.pd_I);
    const FormationTarget<double> target =
        generator.CalcTarget(Usbl(follower, leader.pd_I), follower.psi);
    run.finite = run.finite && target.offset_I.allFinite() && target.e.allFinite() &&
                 target.pd_dot_I.allFinite() && std::isfinite(target.chi_target);
    const ExactTarget exact = CalcExactTarget(mission, mission.speed() * t - dx, dy);
    pd[k] = leader.pd_I + target.offset_I;
    pd_dot[k] = target.pd_dot_I;
    segment[k] = exact.segment < 0 ? 0 : exact.segment;  // the extension continues segment 0
    run.max_position_error = std::max(run.max_position_error, (pd[k] - exact.pd_I).norm());
    const Vector2<double> pd_from_e = follower.p_I - Rotation(follower.psi) * target.e;
    run.max_error_from_e = std::max(run.max_error_from_e, (pd_from_e - exact.pd_I).norm());
    run.max_course_error =
        std::max(run.max_course_error, std::abs(math::WrapToPi(target.chi_target - exact.chi)));
    if (k > 0) {
      const double step = (pd[k] - pd[k - 1]).norm();
      run.max_step = std::max(run.max_step, step);
      if (step > 0.1) ++run.big_steps;
    }
    run.max_pieces = std::max(run.max_pieces, generator.piece_count());
    run.truncated = run.truncated || generator.history_truncated();
  }
  for (int k = 1; k < steps; ++k) {
    if (segment[k - 1] != segment[k + 1]) {
      ++run.skipped_fd;
      continue;
    }
    const Vector2<double> fd = (pd[k + 1] - pd[k - 1]) / (2.0 * kDt);
    run.max_fd_error = std::max(run.max_fd_error, (fd - pd_dot[k]).norm());
    const ExactTarget exact = CalcExactTarget(mission, mission.speed() * k * kDt - dx, dy);
    const Vector2<double> v = Along(exact.chi) * (mission.speed() * (1.0 - exact.kappa * dy));
    run.max_velocity_error = std::max(run.max_velocity_error, (v - pd_dot[k]).norm());
  }
  run.ignored = generator.ignored_broadcasts();
  return run;
}

bool AllFinite(const FormationTarget<double>& target) {
  return target.offset_I.allFinite() && target.e.allFinite() && target.pd_dot_I.allFinite() &&
         std::isfinite(target.chi_target);
}

// ---------------------------------------------------------------------------------------------
// Sinc and the closed form of the integral in (5.7)/(5.11)

TEST_CASE(
    "FormationPath: Sinc is sin(x)/x, 1 at 0, and its series meets the closed form at |x| = 0.1",
    "[core][guidance][formation]") {
  REQUIRE(Sinc(0.0) == 1.0);
  for (double x :
       {0.0999999, 0.09999999999, 0.1, 0.10000000001, -0.1, 0.05, 1e-5, 1.0, -3.0, 20.0}) {
    INFO("x = " << x);
    const long double xl = x;
    const double reference = static_cast<double>(std::sin(xl) / xl);
    REQUIRE(std::abs(Sinc(x) - reference) <= 3e-16);
  }
}

TEST_CASE(
    "FormationPath: AutoDiff derivative of Sinc is exact, also at 0 and across the series switch",
    "[core][guidance][formation]") {
  for (double x : {0.0, 1e-9, -1e-6, 1e-4, 0.05, 0.0999999, 0.1, 0.1000001, -0.3, 1.0, 2.5, -7.0}) {
    INFO("x = " << x);
    const AutoDiffXd y = Sinc(AutoDiffXd(x, Eigen::VectorXd::Ones(1)));
    // Closed-form side: the AutoDiff quotient rule loses ~2 eps / |x| (4e-15 at the switch).
    REQUIRE(std::abs(Partial(y, 0) - SincDerivative(x)) <= 1e-14);
    const double h = 1e-6;
    REQUIRE(std::abs(Partial(y, 0) - (Sinc(x + h) - Sinc(x - h)) / (2.0 * h)) <= 1e-10);
  }
  REQUIRE(Partial(Sinc(AutoDiffXd(0.0, Eigen::VectorXd::Ones(1))), 0) == 0.0);
}

TEST_CASE(
    "FormationPath: CalcArcChord equals adaptive quadrature of the integral of R(chi_L - w_L t) "
    "(V_L, 0) (5.7)",
    "[core][guidance][formation]") {
  rc::prop("closed form vs quadrature", [] {
    const double V = *rc::gen::inRange(5, 300) * 0.01;
    const double chi = *rc::gen::inRange(-3142, 3142) * 1e-3;
    const double dx = std::pow(10.0, *rc::gen::inRange(-200, 200) * 0.01);  // 0.01 .. 100 m
    const double sign = *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
    double w = 0.0;
    switch (*rc::gen::inRange(0, 8)) {
      case 0:
        w = 0.0;
        break;
      case 1:
        w = sign * 1e-9;
        break;
      case 2:
        w = sign * 1e-4;
        break;
      case 3:
        w = sign * 0.2 * (1.0 - 1e-9) * V / dx;
        break;  // theta / 2 just below 0.1
      case 4:
        w = sign * 0.2 * (1.0 + 1e-9) * V / dx;
        break;  // just above the switch
      case 5:
        w = sign * 0.2 * V / dx;
        break;  // on it
      case 6:
        w = *rc::gen::inRange(-1000, 1000) * 1e-3 * 0.2 * V / dx;
        break;  // series side
      default:
        w = *rc::gen::inRange(-12000, 12000) * 1e-3 * V / dx;
        break;  // |theta| <= 12
    }
    const Vector2<double> closed = CalcArcChord(dx, chi, w * dx / V);
    const Vector2<double> quadrature = QuadratureChord(V, chi, w, dx);
    RC_ASSERT((closed - quadrature).norm() <= 1e-11 * std::max(1.0, dx));
    RC_ASSERT(closed.norm() <= dx * (1.0 + 1e-15));
  });
}

TEST_CASE(
    "FormationPath: AutoDiff Jacobian of CalcArcChord matches central differences, also at theta = "
    "0",
    "[core][guidance][formation]") {
  const auto check = [](double dx, double chi, double theta) {
    const auto x = testing::MakeAutoDiffVariables(Eigen::Vector3d(dx, chi, theta));
    const Vector2<AutoDiffXd> y = CalcArcChord(x(0), x(1), x(2));
    Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> y_dyn(2);
    y_dyn << y(0), y(1);
    const Eigen::MatrixXd jac = testing::AutoDiffJacobian(y_dyn, 3);
    const Eigen::MatrixXd fd = testing::CentralDifferenceJacobian(
        [](const Eigen::VectorXd& z) -> Eigen::VectorXd { return CalcArcChord(z(0), z(1), z(2)); },
        Eigen::Vector3d(dx, chi, theta), 1e-6);
    return std::pair<Eigen::MatrixXd, Eigen::MatrixXd>(jac, fd);
  };
  rc::prop("Jacobian", [&] {
    const double dx = *rc::gen::inRange(1, 5000) * 0.01;
    const double chi = *rc::gen::inRange(-3142, 3142) * 1e-3;
    const int kind = *rc::gen::inRange(0, 4);
    const double theta = kind == 0   ? 0.0
                         : kind == 1 ? 0.2
                         : kind == 2 ? *rc::gen::inRange(-100, 100) * 1e-4
                                     : *rc::gen::inRange(-600, 600) * 1e-2;
    const auto [jac, fd] = check(dx, chi, theta);
    RC_ASSERT((jac - fd).cwiseAbs().maxCoeff() <= 1e-7 * std::max(1.0, dx));
  });
  // At theta = 0 the derivatives are known exactly: d/d theta = (dx / 2) [sin chi, -cos chi].
  const double dx = 7.0;
  const double chi = 0.4;
  const auto [jac, fd] = check(dx, chi, 0.0);
  REQUIRE(std::abs(jac(0, 2) - 0.5 * dx * std::sin(chi)) <= 1e-15);
  REQUIRE(std::abs(jac(1, 2) + 0.5 * dx * std::cos(chi)) <= 1e-15);
  REQUIRE(std::abs(jac(0, 0) - std::cos(chi)) <= 1e-15);
  REQUIRE(std::abs(jac(1, 1) - dx * std::cos(chi)) <= 1e-14);
}

// ---------------------------------------------------------------------------------------------
// The three strategies as functions of the present broadcast

TEST_CASE("FormationPath: CalcLeaderCurvature floors V_L at min_speed and clamps to max_curvature",
          "[core][guidance][formation]") {
  const Strategy3Options o;  // min_speed 0.05, max_curvature 1
  REQUIRE(CalcLeaderCurvature(0.5, 0.05, o) == Approx(0.1).epsilon(1e-15));
  REQUIRE(CalcLeaderCurvature(0.5, -0.05, o) == Approx(-0.1).epsilon(1e-15));
  REQUIRE(CalcLeaderCurvature(0.0, 0.01, o) == Approx(0.2).epsilon(1e-15));   // 0.01 / 0.05
  REQUIRE(CalcLeaderCurvature(-0.3, 0.01, o) == Approx(0.2).epsilon(1e-15));  // negative: floor
  REQUIRE(CalcLeaderCurvature(0.0, 0.1, o) == 1.0);                           // 2 -> clamped
  REQUIRE(CalcLeaderCurvature(0.0, -5.0, o) == -1.0);
  REQUIRE(CalcLeaderCurvature(0.0, 0.0, o) == 0.0);
}

TEST_CASE(
    "FormationPath: every strategy's e is R(psi)^T (p - pd) with pd = pL + offset_I (4.1), (5.11)",
    "[core][guidance][formation]") {
  rc::prop("e consistent", [] {
    const Vector2<double> p(*rc::gen::inRange(-1000, 1000) * 0.1,
                            *rc::gen::inRange(-1000, 1000) * 0.1);
    const Vector2<double> pL(*rc::gen::inRange(-1000, 1000) * 0.1,
                             *rc::gen::inRange(-1000, 1000) * 0.1);
    const double psi = *rc::gen::inRange(-3142, 3142) * 1e-3;
    const LeaderBroadcast<double> b{*rc::gen::inRange(-100, 200) * 0.01,
                                    *rc::gen::inRange(-3142, 3142) * 1e-3,
                                    *rc::gen::inRange(-200, 200) * 1e-3};
    const double dx = *rc::gen::inRange(1, 500) * 0.1;
    const double dy = *rc::gen::inRange(-200, 200) * 0.1;
    const double r = *rc::gen::inRange(-100, 100) * 0.01;
    const Vector2<double> usbl_B = Rotation(psi).transpose() * (pL - p);
    for (const FormationTarget<double>& target :
         {CalcStrategy1Target(b, usbl_B, psi, r, dx, dy),
          CalcStrategy2Target(b, usbl_B, psi, dx, dy),
          CalcStrategy3Target(b, usbl_B, psi, dx, dy, Strategy3Options{})}) {
      const Vector2<double> e = Rotation(psi).transpose() * (p - (pL + target.offset_I));
      RC_ASSERT((target.e - e).norm() <= 1e-11);
    }
  });
}

TEST_CASE(
    "FormationPath: strategy 1 keeps the leader at (dx, -dy) in {B}, strategy 2 at R(chi_L) (-dx, "
    "dy)",
    "[core][guidance][formation]") {
  const LeaderBroadcast<double> b{0.5, 0.3, 0.05};
  const double dx = 10.0;
  const double dy = 4.0;
  const double psi = 1.1;
  // Follower exactly at the strategy-1 target: the USBL sees the leader at delta = [dx, -dy].
  const Vector2<double> delta(dx, -dy);
  const FormationTarget<double> s1 = CalcStrategy1Target(b, delta, psi, 0.2, dx, dy);
  REQUIRE(s1.e.norm() <= 1e-15);
  REQUIRE(s1.chi_target == psi);
  // Straight leader, follower heading along the leader's course: strategies 1 and 2 agree, and
  // strategy 3 (5.7) reduces to the same rigid offset R(chi_L)[-dx, dy].
  const LeaderBroadcast<double> straight{0.5, psi, 0.0};
  const Vector2<double> usbl_B(3.0, -7.0);
  const FormationTarget<double> a = CalcStrategy1Target(straight, usbl_B, psi, 0.0, dx, dy);
  const FormationTarget<double> c = CalcStrategy2Target(straight, usbl_B, psi, dx, dy);
  const FormationTarget<double> d =
      CalcStrategy3Target(straight, usbl_B, psi, dx, dy, Strategy3Options{});
  REQUIRE((a.offset_I - c.offset_I).norm() <= 1e-14);
  REQUIRE((a.pd_dot_I - c.pd_dot_I).norm() <= 1e-14);
  REQUIRE((d.offset_I - c.offset_I).norm() <= 1e-14);
  REQUIRE((d.pd_dot_I - c.pd_dot_I).norm() <= 1e-14);
  REQUIRE((c.offset_I - Rotation(psi) * Vector2<double>(-dx, dy)).norm() <= 1e-14);
  // On an arc strategy 2's target runs faster than the leader by the w_L dx term (Sec. 5.1.1).
  const FormationTarget<double> turning = CalcStrategy2Target(b, usbl_B, psi, dx, 0.0);
  REQUIRE(turning.pd_dot_I.norm() == Approx(std::hypot(0.5, 0.05 * dx)).epsilon(1e-14));
}

TEST_CASE(
    "FormationPath: on a constant-curvature path pd_dot (5.14) is the time derivative of pd (5.7)",
    "[core][guidance][formation]") {
  // AutoDiff in time t, with the formation parameters and the speed as constants (empty
  // derivative vectors), which also checks the evaluated-temporaries rule of docs/scalars.md.
  rc::prop("(5.14) = d/dt (5.7), strategies 1-3", [] {
    const double V = *rc::gen::inRange(10, 200) * 0.01;
    const double kappa = *rc::gen::inRange(-900, 900) * 1e-3;
    const double w = kappa * V;
    const double chi0 = *rc::gen::inRange(-3142, 3142) * 1e-3;
    const double t = *rc::gen::inRange(0, 1000) * 0.1;
    const double dx = *rc::gen::inRange(1, 500) * 0.1;
    const double dy = *rc::gen::inRange(-100, 100) * 0.1;
    const double psi0 = *rc::gen::inRange(-3142, 3142) * 1e-3;
    const double r = *rc::gen::inRange(-50, 50) * 0.01;
    const AutoDiffXd t_ad(t, Eigen::VectorXd::Ones(1));
    const AutoDiffXd w_ad(w);
    const AutoDiffXd turned = w_ad * t_ad;
    const AutoDiffXd chi_ad = AutoDiffXd(chi0) + turned;
    const AutoDiffXd r_ad(r);
    const AutoDiffXd yawed = r_ad * t_ad;
    const AutoDiffXd psi_ad = AutoDiffXd(psi0) + yawed;
    const LeaderBroadcast<AutoDiffXd> b{AutoDiffXd(V), chi_ad, w_ad};
    const Vector2<AutoDiffXd> usbl_B(AutoDiffXd(1.0), AutoDiffXd(-2.0));
    const Vector2<double> pL_dot = Along(chi_ad.value()) * V;
    const FormationTarget<AutoDiffXd> targets[] = {
        CalcStrategy1Target(b, usbl_B, psi_ad, r_ad, AutoDiffXd(dx), AutoDiffXd(dy)),
        CalcStrategy2Target(b, usbl_B, psi_ad, AutoDiffXd(dx), AutoDiffXd(dy)),
        CalcStrategy3Target(b, usbl_B, psi_ad, AutoDiffXd(dx), AutoDiffXd(dy), Strategy3Options{})};
    for (const FormationTarget<AutoDiffXd>& target : targets) {
      for (int i = 0; i < 2; ++i) {
        RC_ASSERT(std::abs(Partial(target.offset_I(i), 0) + pL_dot(i) -
                           target.pd_dot_I(i).value()) <= 1e-12);
      }
    }
    // The target course turns with the leader (5.4).
    RC_ASSERT(std::abs(Partial(targets[2].chi_target, 0) - w) <= 1e-15);
  });
}

TEST_CASE("FormationPath: AutoDiff Jacobian of CalcStrategy3Target matches central differences",
          "[core][guidance][formation]") {
  const Strategy3Options options;
  rc::prop("Jacobian in (V_L, chi_L, w_L, psi, usbl_B)", [&] {
    const double V = *rc::gen::inRange(10, 200) * 0.01;
    const double kappa = *rc::gen::inRange(-900, 900) * 1e-3;
    Eigen::VectorXd x(6);
    x << V, *rc::gen::inRange(-3142, 3142) * 1e-3, kappa * V, *rc::gen::inRange(-3142, 3142) * 1e-3,
        *rc::gen::inRange(-300, 300) * 0.1, *rc::gen::inRange(-300, 300) * 0.1;
    const double dx = *rc::gen::inRange(1, 500) * 0.1;
    const double dy = *rc::gen::inRange(-100, 100) * 0.1;
    const auto f = [&](const Eigen::VectorXd& z) -> Eigen::VectorXd {
      const FormationTarget<double> target =
          CalcStrategy3Target(LeaderBroadcast<double>{z(0), z(1), z(2)},
                              Vector2<double>(z(4), z(5)), z(3), dx, dy, options);
      Eigen::VectorXd y(7);
      y << target.offset_I, target.e, target.pd_dot_I, target.chi_target;
      return y;
    };
    const auto v = testing::MakeAutoDiffVariables(x);
    const FormationTarget<AutoDiffXd> target = CalcStrategy3Target(
        LeaderBroadcast<AutoDiffXd>{v(0), v(1), v(2)}, Vector2<AutoDiffXd>(v(4), v(5)), v(3),
        AutoDiffXd(dx), AutoDiffXd(dy), options);
    Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> y(7);
    y << target.offset_I(0), target.offset_I(1), target.e(0), target.e(1), target.pd_dot_I(0),
        target.pd_dot_I(1), target.chi_target;
    const Eigen::MatrixXd jac = testing::AutoDiffJacobian(y, 6);
    const Eigen::MatrixXd fd = testing::CentralDifferenceJacobian(f, x, 1e-6);
    RC_ASSERT((jac - fd).cwiseAbs().maxCoeff() <= 1e-6 * std::max(1.0, dx * dx));
    // The values agree with the double instantiation.
    const Eigen::VectorXd y_double = f(x);
    for (int i = 0; i < 7; ++i) RC_ASSERT(std::abs(y(i).value() - y_double(i)) <= 1e-13);
  });
}

TEST_CASE(
    "FormationPath: the raw strategy 3 stays finite and bounded for any finite broadcast, V_L = 0 "
    "and V_L < 0 included",
    "[core][guidance][formation]") {
  const Strategy3Options options;
  rc::prop("finite, bounded", [&] {
    const int kind = *rc::gen::inRange(0, 4);
    const double V = kind == 0 ? 0.0 : kind == 1 ? 1e-300 : *rc::gen::inRange(-200, 200) * 0.01;
    const double w = *rc::gen::inRange(0, 2) == 0 ? 0.0 : *rc::gen::inRange(-2000, 2000) * 1e-3;
    const LeaderBroadcast<double> b{V, *rc::gen::inRange(-10000, 10000) * 1e-3, w};
    const double dx = *rc::gen::inRange(1, 1000) * 0.1;
    const double dy = *rc::gen::inRange(-200, 200) * 0.1;
    const FormationTarget<double> target =
        CalcStrategy3Target(b, Vector2<double>(1.0, 2.0), 0.3, dx, dy, options);
    RC_ASSERT(AllFinite(target));
    RC_ASSERT(target.offset_I.norm() <= dx + std::abs(dy) + 1e-12);
    RC_ASSERT(target.pd_dot_I.norm() <=
              std::abs(V) * (1.0 + options.max_curvature * std::abs(dy)) + 1e-15);
    RC_ASSERT(std::abs(target.chi_target - b.chi_L) <= options.max_curvature * dx * (1.0 + 1e-15));
    if (V == 0.0) RC_ASSERT(target.pd_dot_I.norm() == 0.0);
  });
}

// ---------------------------------------------------------------------------------------------
// The path generator along the leader's recorded path

TEST_CASE(
    "FormationPath: the generator's target is exactly dx back along the mission and dy to its "
    "right",
    "[core][guidance][formation]") {
  const Mission mission(MakeLawnmowerSpec());
  const double dy = GENERATE(5.0, -3.0, 0.0);
  INFO("dy = " << dy);
  const MissionRun run = RunMission(mission, 10.0, dy, Strategy3Options{}, 7);
  REQUIRE(run.finite);
  REQUIRE(run.max_position_error <= 1e-9);
  REQUIRE(run.max_error_from_e <= 1e-9);
  REQUIRE(run.max_course_error <= 1e-12);
  REQUIRE(run.max_velocity_error <= 1e-12);
  REQUIRE(run.max_fd_error <= 1e-5);
  REQUIRE(run.skipped_fd <= 8);  // at most two central differences per target join
  REQUIRE(run.max_pieces <= 6);  // merged: one piece per segment (+1 at a change)
  REQUIRE_FALSE(run.truncated);
  REQUIRE(run.ignored == 0);
}

TEST_CASE(
    "FormationPath: with dx longer than a segment (dx = 50 m on the lawnmower) the target stays "
    "exact",
    "[core][guidance][formation]") {
  // The lawnmower's arcs are 31.4 m and its legs 40 m: the target is up to two segments behind
  // the leader, outside the thesis's assumption (dx shorter than the shortest segment).
  const Mission mission(MakeLawnmowerSpec());
  const MissionRun run = RunMission(mission, 50.0, 4.0, Strategy3Options{}, 11);
  REQUIRE(run.finite);
  REQUIRE(run.max_position_error <= 1e-9);
  REQUIRE(run.max_error_from_e <= 1e-9);
  REQUIRE(run.max_course_error <= 1e-12);
  REQUIRE(run.max_velocity_error <= 1e-12);
  REQUIRE(run.max_fd_error <= 1e-5);
  REQUIRE_FALSE(run.truncated);
}

TEST_CASE(
    "FormationPath: segment changes: no jump with the recorded path, the Fig. 7.6 jump without it",
    "[core][guidance][formation]") {
  const Mission mission(MakeLawnmowerSpec());  // shortest segment 31.4 m > dx = 10 m
  const double dx = 10.0;
  const double dy = 5.0;
  const MissionRun smooth = RunMission(mission, dx, dy, Strategy3Options{}, 3);
  // At 0.5 m/s and 100 Hz the target moves 0.5 (1 + |kappa| dy) 0.01 <= 7.5 mm per step.
  REQUIRE(smooth.max_step <= 0.5 * (1.0 + 0.1 * dy) * kDt + 1e-9);
  REQUIRE(smooth.big_steps == 0);
  // Negative control: the raw (5.11)/(5.14) with the present w_L only jumps at each of the four
  // segment changes of the leader, and is then wrong while the target is still on the previous
  // segment.
  Strategy3Options raw;
  raw.avoid_discontinuities = false;
  const MissionRun jumpy = RunMission(mission, dx, dy, raw, 3);
  REQUIRE(jumpy.finite);
  REQUIRE(jumpy.max_step > 0.5);
  REQUIRE(jumpy.big_steps == 4);
  REQUIRE(jumpy.max_position_error > 1.0);
}

TEST_CASE("FormationPath: on a constant-curvature path the generator equals the raw (5.11)/(5.14)",
          "[core][guidance][formation]") {
  const double angle = GENERATE(2.0 * math::kPi, -2.0 * math::kPi);
  MissionSpec spec;
  spec.course = 0.7;
  spec.speed = 0.5;
  spec.segments = {SegmentSpec::Arc(20.0, angle)};
  const Mission circle(spec);
  const double dx = 8.0;
  const double dy = 3.0;
  Strategy3PathGenerator generator(dx, dy);
  const Vector2<double> usbl_B(2.0, -1.0);
  const double psi = 0.4;
  double max_difference = 0.0;
  for (int k = 0; k <= 6000; ++k) {
    const double t = k * kDt;
    const PathSample<double> leader = circle.Evaluate(t);
    const LeaderBroadcast<double> b{circle.speed(), leader.chi, leader.chi_dot};
    generator.AddBroadcast(t, b);
    if (circle.speed() * t < dx) continue;  // still on the start-up extension
    const FormationTarget<double> history = generator.CalcTarget(usbl_B, psi);
    const FormationTarget<double> raw =
        CalcStrategy3Target(b, usbl_B, psi, dx, dy, Strategy3Options{});
    max_difference = std::max({max_difference, (history.offset_I - raw.offset_I).norm(),
                               (history.e - raw.e).norm(), (history.pd_dot_I - raw.pd_dot_I).norm(),
                               std::abs(history.chi_target - raw.chi_target)});
  }
  REQUIRE(max_difference <= 1e-10);
  REQUIRE(generator.piece_count() == 1);
}

TEST_CASE(
    "FormationPath: a leader that slows to a stop, turns on the spot and drives off leaves a "
    "corner",
    "[core][guidance][formation]") {
  // East at 0.5 m/s until t = 20 s, V_L ramps to exactly 0 at t = 30 s, stopped until 40 s,
  // turns on the spot at w_L = 0.1 rad/s (V_L = 0) until 50 s, then ramps up to 0.5 m/s in 1 s
  // on the new course and drives on until 80 s.
  const double dx = 10.0;
  const double dy = 5.0;
  const double chi0 = math::kPi / 2.0;
  const double chi_new = chi0 + 1.0;
  const auto speed = [](double t) {
    if (t <= 20.0) return 0.5;
    if (t <= 30.0) return std::max(0.0, 0.5 * (30.0 - t) / 10.0);
    if (t <= 50.0) return 0.0;
    if (t <= 51.0) return 0.5 * (t - 50.0);
    return 0.5;
  };
  const auto distance = [](double t) {  // integral of speed
    if (t <= 20.0) return 0.5 * t;
    if (t <= 30.0) return 10.0 + 0.5 * (t - 20.0) - 0.025 * (t - 20.0) * (t - 20.0);
    if (t <= 50.0) return 12.5;
    if (t <= 51.0) return 12.5 + 0.25 * (t - 50.0) * (t - 50.0);
    return 12.75 + 0.5 * (t - 51.0);
  };
  const Vector2<double> corner = Along(chi0) * 12.5;
  const auto leader_position = [&](double t) {
    const double s = distance(t);
    return s <= 12.5 ? Vector2<double>(Along(chi0) * s)
                     : Vector2<double>(corner + Along(chi_new) * (s - 12.5));
  };
  // The exact target on the polyline start-extension -> corner -> new course.
  const auto exact = [&](double t) {
    const double s = distance(t) - dx;
    if (s <= 12.5) return Vector2<double>(Along(chi0) * s + Right(chi0) * dy);
    return Vector2<double>(corner + Along(chi_new) * (s - 12.5) + Right(chi_new) * dy);
  };
  Strategy3PathGenerator generator(dx, dy);
  const Strategy3Options options;
  const Vector2<double> follower(-30.0, 12.0);
  const double psi = -0.5;
  double max_error = 0.0;
  Vector2<double> pd_at_stop(0.0, 0.0);
  bool finite = true;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * kDt;
    const double chi = t <= 40.0 ? chi0 : t <= 50.0 ? chi0 + 0.1 * (t - 40.0) : chi_new;
    const double w = (t > 40.0 && t < 50.0) ? 0.1 : 0.0;
    const LeaderBroadcast<double> b{speed(t), chi, w};
    generator.AddBroadcast(t, b);
    const Vector2<double> pL = leader_position(t);
    const Vector2<double> usbl_B = Rotation(psi).transpose() * (pL - follower);
    const FormationTarget<double> target = generator.CalcTarget(usbl_B, psi);
    const FormationTarget<double> raw = CalcStrategy3Target(b, usbl_B, psi, dx, dy, options);
    finite = finite && AllFinite(target) && AllFinite(raw);
    const Vector2<double> pd = pL + target.offset_I;
    const double s_target = distance(t) - dx;
    if (std::abs(s_target - 12.5) > 0.01) max_error = std::max(max_error, (pd - exact(t)).norm());
    if (k == 3000) pd_at_stop = pd;
    if (t >= 30.0 && t <= 50.0) {
      // Stopped (also while turning on the spot): the target holds still, pd_dot = 0.
      REQUIRE((pd - pd_at_stop).norm() <= 1e-12);
      REQUIRE(target.pd_dot_I.norm() == 0.0);
      REQUIRE(raw.pd_dot_I.norm() == 0.0);
      REQUIRE(raw.offset_I.norm() <= dx + dy);
    }
  }
  REQUIRE(finite);
  REQUIRE(max_error <= 1e-9);
  REQUIRE(generator.ignored_broadcasts() == 0);
  REQUIRE_FALSE(generator.history_truncated());
}

TEST_CASE(
    "FormationPath: a course reversal (chi_L jumps by pi) is a cusp the target passes dx / V_L "
    "later",
    "[core][guidance][formation]") {
  const double dx = 10.0;
  const double dy = 5.0;
  const double V = 0.5;
  const double chi0 = math::kPi / 2.0;  // East
  const Vector2<double> u = Along(chi0);
  // Broadcasts up to k_cusp report East, from k_cusp + 1 on West: the leader reached the cusp on
  // its old course and the course change it cannot explain is a corner at the leader, at
  // t_cusp = (k_cusp + 1) dt, 20 m from the start.
  const int k_cusp = 3999;
  const double t_cusp = (k_cusp + 1) * kDt;
  const Vector2<double> cusp = u * (V * t_cusp);
  Strategy3PathGenerator generator(dx, dy);
  const Vector2<double> follower(-5.0, 3.0);
  const double psi = 2.0;
  double max_error = 0.0;
  double max_step = 0.0;
  Vector2<double> previous(0.0, 0.0);
  bool finite = true;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * kDt;
    // After the cusp the leader broadcasts the wrapped reversed course -pi/2.
    const LeaderBroadcast<double> b{V, k <= k_cusp ? chi0 : -math::kPi / 2.0, 0.0};
    generator.AddBroadcast(t, b);
    const double since = k <= k_cusp ? 0.0 : V * (t - t_cusp);
    const Vector2<double> pL =
        k <= k_cusp ? Vector2<double>(u * (V * t)) : Vector2<double>(cusp - u * since);
    if (k == k_cusp + 1) REQUIRE((pL - u * 20.0).norm() <= 1e-12);
    const Vector2<double> usbl_B = Rotation(psi).transpose() * (pL - follower);
    const FormationTarget<double> target = generator.CalcTarget(usbl_B, psi);
    const FormationTarget<double> raw =
        CalcStrategy3Target(b, usbl_B, psi, dx, dy, Strategy3Options{});
    finite = finite && AllFinite(target) && AllFinite(raw);
    const Vector2<double> pd = pL + target.offset_I;
    if (k > 0) max_step = std::max(max_step, (pd - previous).norm());
    previous = pd;
    if (k <= k_cusp) continue;
    Vector2<double> expected;
    Vector2<double> expected_velocity;
    double expected_course;
    if (since < dx) {  // still on the old leg, moving towards the cusp
      expected = cusp - u * (dx - since) + Right(chi0) * dy;
      expected_velocity = u * V;
      expected_course = chi0;
    } else {  // on the new leg, whose right is the old left
      expected = cusp - u * (since - dx) - Right(chi0) * dy;
      expected_velocity = -u * V;
      expected_course = -math::kPi / 2.0;
    }
    if (std::abs(since - dx) < 0.01) continue;
    max_error =
        std::max({max_error, (pd - expected).norm(), (target.pd_dot_I - expected_velocity).norm(),
                  std::abs(math::WrapToPi(target.chi_target - expected_course))});
  }
  REQUIRE(finite);
  REQUIRE(max_error <= 1e-9);
  // Passing the cusp flips the side: a jump of 2 dy, once.
  REQUIRE(max_step == Approx(2.0 * dy).margin(0.01));
}

TEST_CASE("FormationPath: a leader backing up (V_L < 0) retraces its recorded path",
          "[core][guidance][formation]") {
  // East at 0.5 m/s for 40 s (20 m), V_L ramps to -0.5 m/s over 2 s, then backs for 38 s to
  // 1 m from the start: the history shrinks with it, the target backs along the line.
  const double dx = 10.0;
  const double dy = -2.0;
  const double chi0 = math::kPi / 2.0;
  const auto speed = [](double t) {
    if (t <= 40.0) return 0.5;
    if (t <= 42.0) return std::max(-0.5, 0.5 - 0.5 * (t - 40.0));
    return -0.5;
  };
  const auto distance = [](double t) {
    if (t <= 40.0) return 0.5 * t;
    if (t <= 42.0) return 20.0 + 0.5 * (t - 40.0) - 0.25 * (t - 40.0) * (t - 40.0);
    return 20.0 - 0.5 * (t - 42.0);
  };
  Strategy3PathGenerator generator(dx, dy);
  const Vector2<double> follower(4.0, -9.0);
  const double psi = -2.5;
  double max_error = 0.0;
  double max_length_error = 0.0;
  bool finite = true;
  for (int k = 0; k <= 8000; ++k) {
    const double t = k * kDt;
    const LeaderBroadcast<double> b{speed(t), chi0, 0.0};
    generator.AddBroadcast(t, b);
    const Vector2<double> pL = Along(chi0) * distance(t);
    const FormationTarget<double> target =
        generator.CalcTarget(Rotation(psi).transpose() * (pL - follower), psi);
    finite = finite && AllFinite(target);
    const Vector2<double> expected = pL - Along(chi0) * dx + Right(chi0) * dy;
    max_error = std::max({max_error, (pL + target.offset_I - expected).norm(),
                          (target.pd_dot_I - Along(chi0) * speed(t)).norm()});
    max_length_error =
        std::max(max_length_error, std::abs(generator.history_length() - distance(t)));
  }
  REQUIRE(finite);
  REQUIRE(max_error <= 1e-9);
  REQUIRE(max_length_error <= 1e-9);
  REQUIRE(generator.history_length() == Approx(1.0).margin(1e-9));
  REQUIRE_FALSE(generator.history_truncated());
}

TEST_CASE(
    "FormationPath: broadcasts held between 5 s acoustic updates are dead-reckoned, then refitted "
    "exactly",
    "[core][guidance][formation]") {
  // The lawnmower leader's broadcast reaches the follower every 5 s (the TDMA cycle of Ch. 6)
  // and is held in between. Between updates the newest 2.5 m of path are dead-reckoned with the
  // held curvature (wrong once the leader has changed segment); at each update that stretch is
  // recorded again with the curvature change placed exactly, so the target is exact there.
  const Mission mission(MakeLawnmowerSpec());
  const double dx = GENERATE(10.0, 50.0);
  const double dy = 5.0;
  Strategy3PathGenerator generator(dx, dy);
  LeaderBroadcast<double> held{0.0, 0.0, 0.0};
  double max_error_at_updates = 0.0;
  double max_error = 0.0;
  const int steps = static_cast<int>(std::floor(mission.duration() / kDt));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * kDt;
    const PathSample<double> leader = mission.Evaluate(t);
    const bool update = k % 500 == 0;
    if (update) held = LeaderBroadcast<double>{mission.speed(), leader.chi, leader.chi_dot};
    generator.AddBroadcast(t, held);
    const FormationTarget<double> target = generator.CalcTarget(leader.pd_I, 0.0);  // follower at 0
    const double error = (leader.pd_I + target.offset_I -
                          CalcExactTarget(mission, mission.speed() * t - dx, dy).pd_I)
                             .norm();
    max_error = std::max(max_error, error);
    if (update) max_error_at_updates = std::max(max_error_at_updates, error);
  }
  REQUIRE(max_error_at_updates <= 1e-9);
  // Dead-reckoning 2.5 m straight instead of on a 10 m radius arc (or the reverse) displaces the
  // path behind by about L^2 kappa / 2 = 0.31 m.
  REQUIRE(max_error <= 0.35);
  REQUIRE(generator.piece_count() <= 6);
  REQUIRE_FALSE(generator.history_truncated());
}

TEST_CASE("FormationPath: the generator on AutoDiff gives the double values and exact derivatives",
          "[core][guidance][formation][autodiff]") {
  // One source for two scalars: BasicStrategy3PathGenerator<AutoDiffXd> fed the lawnmower
  // leader's broadcasts (fresh every 5 s, held in between, with its segment changes) carries
  // the derivative of the target with respect to a perturbation a of the broadcasts,
  // (V_L, chi_L, w_L) -> (V_L (1 + a), chi_L + a, w_L (1 - a)). Its values must equal the double
  // generator's bit for bit, its derivatives central differences of the double generator.
  const Mission mission(MakeLawnmowerSpec());
  const double dx = 10.0;
  const double dy = 5.0;
  const double step = 0.1;
  const int steps = static_cast<int>(std::floor(mission.duration() / step));
  const auto broadcast = [&](int k, const auto& a) {
    using S = std::decay_t<decltype(a)>;
    const PathSample<double> leader = mission.Evaluate((k - k % 50) * step);  // fresh every 5 s
    return LeaderBroadcast<S>{S(mission.speed() * (1.0 + a)), S(leader.chi + a),
                              S(leader.chi_dot * (1.0 - a))};
  };
  const Vector2<double> usbl_B(3.0, -2.0);
  const double psi = 0.3;
  // e of the double generator at every 200th step (offset by 37 steps: at the multiples of 5 s
  // the target sits exactly on the join of an arc and a line of the lawnmower, where e is only
  // one-sidedly differentiable), for a perturbation a.
  const auto run_double = [&](double a) {
    Strategy3PathGenerator g(dx, dy);
    std::vector<Vector2<double>> out;
    for (int k = 0; k <= steps; ++k) {
      g.AddBroadcast(k * step, broadcast(k, a));
      if (k % 200 == 37) out.push_back(g.CalcTarget(usbl_B, psi).e);
    }
    return out;
  };
  const std::vector<Vector2<double>> nominal = run_double(0.0);
  const double h = 1e-6;
  const std::vector<Vector2<double>> plus = run_double(h);
  const std::vector<Vector2<double>> minus = run_double(-h);

  BasicStrategy3PathGenerator<AutoDiffXd> g(dx, dy);
  const AutoDiffXd a(0.0, Eigen::VectorXd::Ones(1));
  const Vector2<AutoDiffXd> usbl_ad = usbl_B.cast<AutoDiffXd>();
  const AutoDiffXd psi_ad(psi);
  std::size_t sample = 0;
  double max_value_difference = 0.0;
  double max_derivative_error = 0.0;
  for (int k = 0; k <= steps; ++k) {
    g.AddBroadcast(k * step, broadcast(k, a));
    if (k % 200 != 37) continue;
    const FormationTarget<AutoDiffXd> target = g.CalcTarget(usbl_ad, psi_ad);
    for (int i = 0; i < 2; ++i) {
      max_value_difference =
          std::max(max_value_difference, std::abs(target.e(i).value() - nominal[sample](i)));
      const double derivative =
          target.e(i).derivatives().size() > 0 ? target.e(i).derivatives()(0) : 0.0;
      const double central = (plus[sample](i) - minus[sample](i)) / (2.0 * h);
      max_derivative_error = std::max(max_derivative_error,
                                      std::abs(derivative - central) / (1.0 + std::abs(central)));
    }
    ++sample;
  }
  REQUIRE(sample == nominal.size());
  REQUIRE(max_value_difference == 0.0);
  REQUIRE(max_derivative_error <= 1e-5);
  // The derivative is not trivially zero: a speed and course perturbation moves the target.
  const FormationTarget<AutoDiffXd> last = g.CalcTarget(usbl_ad, psi_ad);
  REQUIRE(last.e(0).derivatives().norm() + last.e(1).derivatives().norm() > 1.0);
  // CastFrom carries the state over, values only.
  const Strategy3PathGenerator back = Strategy3PathGenerator::CastFrom(g);
  REQUIRE(back.piece_count() == g.piece_count());
  REQUIRE(back.CalcTarget(usbl_B, psi).e(0) == last.e(0).value());
  REQUIRE(back.CalcTarget(usbl_B, psi).e(1) == last.e(1).value());
}

TEST_CASE("FormationPath: a full history drops its oldest piece and reports truncation within dx",
          "[core][guidance][formation]") {
  // w_L alternating in sign at every broadcast (course held): each interval adds a piece of the
  // other curvature, so nothing merges and 200 broadcasts overflow the 64 pieces.
  const auto run = [](double dx) {
    Strategy3PathGenerator generator(dx, 2.0);
    bool truncated_before_drop = false;
    bool finite = true;
    for (int k = 0; k <= 200; ++k) {
      generator.AddBroadcast(k * kDt, LeaderBroadcast<double>{0.5, 0.3, k % 2 == 0 ? 0.05 : -0.05});
      if (generator.dropped_pieces() == 0) truncated_before_drop |= generator.history_truncated();
      REQUIRE(generator.piece_count() <= Strategy3PathGenerator::kCapacity);
      finite = finite && AllFinite(generator.CalcTarget(Vector2<double>(1.0, 1.0), 0.0));
    }
    REQUIRE_FALSE(truncated_before_drop);
    REQUIRE(finite);
    REQUIRE(generator.piece_count() == Strategy3PathGenerator::kCapacity);
    REQUIRE(generator.dropped_pieces() > 0);
    return generator.history_truncated();
  };
  REQUIRE(run(10.0));        // 64 pieces of 2.5 mm do not reach 10 m back
  REQUIRE_FALSE(run(0.05));  // they do reach 5 cm back: nothing within dx was lost
}

TEST_CASE("FormationPath: non-finite and out-of-order broadcasts are ignored and counted",
          "[core][guidance][formation]") {
  Strategy3PathGenerator generator(10.0, 5.0);
  // Before the first broadcast the leader is taken as {0, 0, 0}: target at [-dx, dy], at rest.
  const FormationTarget<double> initial = generator.CalcTarget(Vector2<double>(0.0, 0.0), 0.0);
  REQUIRE((initial.offset_I - Vector2<double>(-10.0, 5.0)).norm() <= 1e-15);
  REQUIRE(initial.pd_dot_I.norm() == 0.0);
  REQUIRE_FALSE(generator.has_broadcast());
  for (int k = 0; k <= 100; ++k)
    generator.AddBroadcast(k * kDt, LeaderBroadcast<double>{0.5, 0.2, 0.01});
  const Vector2<double> usbl_B(3.0, 4.0);
  const FormationTarget<double> before = generator.CalcTarget(usbl_B, 0.1);
  const double nan = std::nan("");
  const double inf = INFINITY;
  generator.AddBroadcast(0.5, LeaderBroadcast<double>{0.5, 0.2, 0.01});  // earlier
  generator.AddBroadcast(1.0, LeaderBroadcast<double>{0.5, 0.2, 0.01});  // same time
  generator.AddBroadcast(1.01, LeaderBroadcast<double>{nan, 0.2, 0.01});
  generator.AddBroadcast(1.01, LeaderBroadcast<double>{0.5, inf, 0.01});
  generator.AddBroadcast(1.01, LeaderBroadcast<double>{0.5, 0.2, -inf});
  generator.AddBroadcast(nan, LeaderBroadcast<double>{0.5, 0.2, 0.01});
  generator.AddBroadcast(1e308, LeaderBroadcast<double>{50.0, 0.2, 0.01});     // L overflows
  generator.AddBroadcast(1.01, LeaderBroadcast<double>{-2e307, 0.2, -1e308});  // beyond max_speed
  generator.AddBroadcast(1.01, LeaderBroadcast<double>{100.5, 0.2, 0.01});     // beyond max_speed
  REQUIRE(generator.ignored_broadcasts() == 9);
  const FormationTarget<double> after = generator.CalcTarget(usbl_B, 0.1);
  REQUIRE(after.offset_I == before.offset_I);
  REQUIRE(after.e == before.e);
  REQUIRE(after.pd_dot_I == before.pd_dot_I);
  REQUIRE(generator.last_time() == 1.0);
  generator.Reset();
  REQUIRE(generator.ignored_broadcasts() == 0);
  REQUIRE(generator.piece_count() == 0);
  REQUIRE_FALSE(generator.has_broadcast());
}

TEST_CASE("FormationPath: bad formation parameters are rejected with the field, value and rule",
          "[core][guidance][formation][errors]") {
  const Strategy3Options ok;
  REQUIRE_NOTHROW(ValidateStrategy3(10.0, -5.0, ok));
  REQUIRE_THROWS_WITH(ValidateStrategy3(0.0, 5.0, ok), "formation.dx = 0: must be finite and > 0");
  REQUIRE_THROWS_WITH(ValidateStrategy3(-1.0, 5.0, ok),
                      "formation.dx = -1: must be finite and > 0");
  REQUIRE_THROWS_WITH(ValidateStrategy3(INFINITY, 5.0, ok),
                      "formation.dx = inf: must be finite and > 0");
  REQUIRE_THROWS_WITH(ValidateStrategy3(10.0, std::nan(""), ok),
                      "formation.dy = nan: must be finite");
  Strategy3Options bad = ok;
  bad.min_speed = 0.0;
  REQUIRE_THROWS_WITH(ValidateStrategy3(10.0, 5.0, bad),
                      "formation.min_speed = 0: must be finite and > 0");
  bad = ok;
  bad.max_curvature = INFINITY;
  REQUIRE_THROWS_WITH(ValidateStrategy3(10.0, 5.0, bad),
                      "formation.max_curvature = inf: must be finite and > 0");
  bad = ok;
  bad.merge_tolerance = -1e-6;
  REQUIRE_THROWS_WITH(ValidateStrategy3(10.0, 5.0, bad),
                      "formation.merge_tolerance = -1e-06: must be finite and > 0");
  REQUIRE_THROWS_AS(Strategy3PathGenerator(0.0, 1.0), ParameterError);
  REQUIRE_THROWS_WITH(Strategy3PathGenerator(10.0, 1.0, bad, "vehicles[2].formation"),
                      "vehicles[2].formation.merge_tolerance = -1e-06: must be finite and > 0");
}

TEST_CASE("FormationPath: AddBroadcast, CalcTarget and the strategy functions allocate nothing",
          "[core][guidance][formation]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting unavailable (sanitizer build): skipped");
    return;
  }
  Strategy3PathGenerator generator(10.0, 5.0);
  Strategy3Options raw_options;
  raw_options.avoid_discontinuities = false;
  Strategy3PathGenerator raw(10.0, 5.0, raw_options);
  const Mission mission(MakeLawnmowerSpec());
  double sink = 0.0;
  long allocations = 0;
  {
    testing::AllocationCounter counter;
    for (int k = 0; k < 12000; ++k) {  // through the first two segment changes
      const double t = k * kDt;
      const PathSample<double> leader = mission.Evaluate(t);
      const LeaderBroadcast<double> b{mission.speed(), leader.chi, leader.chi_dot};
      generator.AddBroadcast(t, b);
      raw.AddBroadcast(t, b);
      const Vector2<double> usbl_B(1.0, -2.0);
      sink += generator.CalcTarget(usbl_B, 0.3).e(0) + raw.CalcTarget(usbl_B, 0.3).e(1);
      sink += CalcStrategy3Target(b, usbl_B, 0.3, 10.0, 5.0, raw_options).pd_dot_I(0);
      sink += CalcStrategy2Target(b, usbl_B, 0.3, 10.0, 5.0).e(0);
      sink += CalcStrategy1Target(b, usbl_B, 0.3, 0.01, 10.0, 5.0).e(1);
    }
    // The full buffer path too.
    for (int k = 0; k < 200; ++k) {
      generator.AddBroadcast(200.0 + k * kDt,
                             LeaderBroadcast<double>{0.5, 0.3, k % 2 == 0 ? 0.05 : -0.05});
      sink += generator.CalcTarget(Vector2<double>(1.0, 1.0), 0.0).e(0);
    }
    allocations = counter.count();
  }
  REQUIRE(std::isfinite(sink));
  REQUIRE(generator.dropped_pieces() > 0);
  REQUIRE(allocations == 0);
}

}  // namespace
}  // namespace shoal
