#include "proofs/prop46.h"

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/control/closed_loop.h"
#include "proofs/interval/interval.h"
#include "proofs/recheck.h"
#include "tests/common/prop46_inputs.h"
#include "tests/common/tamper.h"

namespace shoal::proofs {
namespace {

// The shared inputs (tests/common/prop46_inputs.h).
Prop46Inputs StationKeeping(double level) { return shoal::testing::Prop46StationKeeping(level); }
Prop46Inputs S1Inputs(double level) { return shoal::testing::Prop46S1Inputs(level); }

const Obligation& Bnb(const Certificate& c) {
  REQUIRE(c.obligations.size() == 1);
  return c.obligations[0];
}

TEST_CASE(
    "Prop46: a station-keeping level set is certified invariant, with the hand-computed bounds",
    "[proofs][prop46]") {
  const Certificate c = CertifyProp46(StationKeeping(0.05));
  INFO(Bnb(c).detail);
  REQUIRE(c.verdict() == Verdict::kPassed);
  // {V <= c}: |e'| <= sqrt(2c), |nu_i| <= sqrt(2c / M_ii), M = diag(37, 47, 9.69).
  REQUIRE(c.conclusions.at("bound.e_prime").hi == Approx(std::sqrt(0.1)).epsilon(1e-14));
  REQUIRE(c.conclusions.at("bound.e_prime").hi >= std::sqrt(0.1));
  REQUIRE(c.conclusions.at("bound.e").hi == Approx(std::sqrt(0.1) + 0.5).epsilon(1e-14));
  REQUIRE(c.conclusions.at("bound.u_tilde").hi == Approx(std::sqrt(0.1 / 37.0)).epsilon(1e-14));
  REQUIRE(c.conclusions.at("bound.v").hi == Approx(std::sqrt(0.1 / 47.0)).epsilon(1e-14));
  REQUIRE(c.conclusions.at("bound.r_tilde").hi == Approx(std::sqrt(0.1 / 9.69)).epsilon(1e-14));
  REQUIRE(c.conclusions.at("bound.nu_tilde").hi == c.conclusions.at("bound.r_tilde").hi);
  const std::optional<Prop46Conclusions> typed = Prop46ConclusionsOf(c);
  REQUIRE(typed.has_value());
  REQUIRE(typed->e_prime == c.conclusions.at("bound.e_prime"));
  REQUIRE(typed->nu_tilde == c.conclusions.at("bound.nu_tilde"));
  REQUIRE(typed->invariant_level == c.conclusions.at("invariant_level"));
  REQUIRE(Bnb(c).margin.lo > 0.0);
}

TEST_CASE("Prop46: the certified invariant set holds along simulated closed-loop trajectories",
          "[proofs][prop46][sim]") {
  // Consistency with the dynamics: integrate the error system (4.7), (4.23) from points of the
  // certified level set with the core's CalcClosedLoopRates (RK4): V never exceeds the level.
  const Prop46Inputs in = StationKeeping(0.05);
  OuterLoopGains<double> g;
  g.K = Matrix2<double>::Identity();
  g.delta = -0.5;
  const OuterLoopController<double> outer(g);
  const InnerLoopController<double> inner(in.model, InnerLoopGains<double>{});
  const Vector2<double> zero = Vector2<double>::Zero();
  auto f = [&](const Eigen::Matrix<double, 5, 1>& x) {
    const ClosedLoopRates<double> r =
        CalcClosedLoopRates<double>(outer, inner, x.head<2>(), x.tail<3>(), zero, zero, zero);
    Eigen::Matrix<double, 5, 1> out;
    out << r.e_prime_dot, r.nu_tilde_dot;
    return out;
  };
  rc::prop("V stays below the certified level", [&] {
    Eigen::Matrix<double, 5, 1> z;
    for (int i = 0; i < 5; ++i) z(i) = *rc::gen::inRange(-1000, 1001) / 1000.0;
    RC_PRE(z.norm() > 1e-3);
    z *= std::sqrt(2.0 * in.level) * (1.0 - 1e-9) / z.norm();
    const double sqrt_m[] = {1.0, 1.0, std::sqrt(37.0), std::sqrt(47.0), std::sqrt(9.69)};
    Eigen::Matrix<double, 5, 1> x;
    for (int i = 0; i < 5; ++i) x(i) = z(i) / sqrt_m[i];
    const double h = 0.01;
    for (int k = 0; k < 2000; ++k) {
      const auto k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      const double V = 0.5 * (x(0) * x(0) + x(1) * x(1) + 37.0 * x(2) * x(2) + 47.0 * x(3) * x(3) +
                              9.69 * x(4) * x(4));
      RC_ASSERT(V <= in.level);
    }
  });
}

TEST_CASE("Prop46: the thesis's S1 gains fail with a certified point where V (4.29) increases",
          "[proofs][prop46]") {
  // With delta = -0.02 the term m_r r_tilde (K B(e'/n) e'_dot / n)_y / |delta| couples e'_y and
  // r_tilde with a coefficient of about m_r k / (n |delta|) = 48 (docs: proofs/prop46.md), so V
  // of (4.29) is not a Lyapunov function of the closed loop at these gains: on every level set
  // the search finds a point with V_dot > 0.
  for (const double level : {0.01, 1.0, 100.0}) {
    const Certificate c = CertifyProp46(S1Inputs(level));
    INFO("level " << level << ": " << Bnb(c).detail);
    REQUIRE(Bnb(c).verdict == Verdict::kFailed);
    REQUIRE(Bnb(c).margin.hi < 0.0);
    REQUIRE(c.conclusions.count("bound.e_prime") == 0);
  }
  // Even with no inputs at all.
  Prop46Inputs none = S1Inputs(0.01);
  none.d_hat = none.d_hat_lateral = none.d_hat_dot = 0.0;
  REQUIRE(CertifyProp46(none).verdict() == Verdict::kFailed);
}

TEST_CASE("Prop46: the failure point is a real point where V_dot > 0 (checked in double)",
          "[proofs][prop46]") {
  // Independent of the interval search: evaluate V_dot in double at the S1 direction the search
  // reports for level 1 (pure r_tilde, d_hat = 0) with the worst admissible d_hat_dot.
  const OuterLoopController<double> outer(OuterLoopGains<double>{});
  const InnerLoopController<double> inner(MedusaParameters<double>{}, InnerLoopGains<double>{});
  const double r_tilde = std::sqrt(2.0 / 9.69);  // V = 1 on the r_tilde axis
  const Vector2<double> zero = Vector2<double>::Zero();
  const ClosedLoopRates<double> r = CalcClosedLoopRates<double>(
      outer, inner, zero, Vector3<double>(0.0, 0.0, r_tilde), zero, zero, zero);
  const double worst = r.lyapunov_rate + 0.025 * r.lyapunov_rate_d_hat_dot.norm();
  REQUIRE(r.lyapunov == Approx(1.0));
  REQUIRE(worst > 0.0);
}

TEST_CASE(
    "Prop46: negative controls just outside the conditions fail or stay inconclusive, never pass",
    "[proofs][prop46]") {
  SECTION("an estimate error the set cannot absorb") {
    Prop46Inputs in = StationKeeping(0.05);
    in.d_tilde = 0.05;
    REQUIRE(CertifyProp46(in).verdict() == Verdict::kFailed);
  }
  SECTION("a d_hat_dot the inner loop (4.22), without feedforward, cannot absorb") {
    Prop46Inputs in = StationKeeping(0.05);
    in.d_hat_dot = 0.01;
    REQUIRE(CertifyProp46(in).verdict() != Verdict::kPassed);
  }
  SECTION("a budget too small to decide") {
    Prop46Inputs in = StationKeeping(0.05);
    in.max_boxes = 50;
    const Certificate c = CertifyProp46(in);
    REQUIRE(c.verdict() == Verdict::kInconclusive);
    REQUIRE_THAT(Bnb(c).detail, Catch::Contains("budget of 50 boxes"));
  }
}

TEST_CASE("Prop46: the thesis-style constants of (4.34)-(4.36) are reported beside the search",
          "[proofs][prop46]") {
  const Certificate c = CertifyProp46(S1Inputs(1.0));
  // epsilon = (theta lambda_min(K) - D_tilde) / sqrt(2 c) = 0.25 / sqrt(2).
  REQUIRE(c.conclusions.at("thesis_style.epsilon").lo ==
          Approx(0.25 / std::sqrt(2.0)).epsilon(1e-12));
  // |nu_d| <= max(1, 1/|delta|) (|d_hat| + |K|) = 50 (0.5 + 0.5) = 50 (4.28): a1 >= alpha |nu_d|^2
  // = 47 * 2500.
  REQUIRE(c.conclusions.at("thesis_style.a1").lo > 47.0 * 2500.0);
  // The norm bounds leave a negative quadratic coefficient: the paper argument needs the cubic
  // drag, and its radius for nu_tilde is far beyond anything physical.
  REQUIRE(c.conclusions.at("thesis_style.nu_quadratic_coefficient").hi < 0.0);
  REQUIRE(c.conclusions.at("thesis_style.nu_tilde_radius").hi > 1000.0);
  // With epsilon tied to E = sqrt(2c), (4.36) asks E > n artanh(1/2) = 2.75 m for D_tilde = 0:
  // at c = 1 the paper argument gives no decrease of V_e' inside the set, at c = 100 it does.
  REQUIRE(c.conclusions.count("thesis_style.e_prime_radius_4_36") == 0);
  const Certificate large = CertifyProp46(S1Inputs(100.0));
  REQUIRE(large.conclusions.count("thesis_style.e_prime_radius_4_36") == 1);
  REQUIRE(large.conclusions.at("thesis_style.e_prime_radius_4_36").hi < std::sqrt(200.0));
}

TEST_CASE("Prop46: certificates recheck, and a flipped digit anywhere is rejected",
          "[proofs][prop46][certificate]") {
  const Certificate c = CertifyProp46(S1Inputs(1.0));  // fast: the search stops at its first point
  const std::string text = FormatCertificateJson(c);
  REQUIRE(RecheckCertificate(ParseCertificateJson(text, "c.json"), "c.json").ok);
  const std::vector<std::size_t> positions = testing::CertificateDigitPositions(text);
  REQUIRE(positions.size() > 100);
  rc::prop("tampering is detected", [&] { testing::CheckTamperingIsDetected(text, positions); });
}

TEST_CASE("Prop46: bad inputs are errors that name the field", "[proofs][prop46][errors]") {
  auto fails = [](void (*edit)(Prop46Inputs&), const char* field) {
    Prop46Inputs in = StationKeeping(0.05);
    edit(in);
    REQUIRE_THROWS_WITH(CertifyProp46(in), Catch::Contains(field));
  };
  fails([](Prop46Inputs& in) { in.level = 0.0; }, "prop46.level");
  fails([](Prop46Inputs& in) { in.level_outer = 0.01; }, "prop46.level_outer");
  fails([](Prop46Inputs& in) { in.d_tilde = -1.0; }, "prop46.bound.d_tilde");
  fails([](Prop46Inputs& in) { in.d_hat_lateral = 1.0; }, "prop46.bound.d_hat_lateral");
  fails([](Prop46Inputs& in) { in.delta = 0.1; }, "delta");
  fails([](Prop46Inputs& in) { in.k_r = 0.0; }, "k_r");
  fails([](Prop46Inputs& in) { in.model.Y_v = 1.0; }, "Y_v");
  fails([](Prop46Inputs& in) { in.max_boxes = 0; }, "prop46.search.max_boxes");
  Certificate c = CertifyProp46(S1Inputs(1.0));
  c.inputs["K.k11"] = {0.4, 0.6};
  REQUIRE_THROWS_AS(RecheckCertificate(c, "box.json"), CertificateError);
}

}  // namespace
}  // namespace shoal::proofs
