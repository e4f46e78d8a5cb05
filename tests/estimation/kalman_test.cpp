// The Kalman filters of Ch. 6 (6.16)-(6.26): chi-square quantiles, the exact discretisation,
// delayed fusion against the undelayed filter, NEES consistency (with a negative control),
// the gate, the leader's EKF on an arc, observability with and without the DVL, bad inputs,
// covariance symmetry and PSD over long random runs, and allocation-free steps.
#include "core/estimation/kalman.h"

#include <rapidcheck/catch.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/validate.h"
#include "tests/common/allocation_counter.h"

namespace shoal {
namespace {

constexpr double kH = 0.2;  // 5 Hz, the thesis's filter rate
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

rc::Gen<double> GenReal(double lo, double hi) {
  return rc::gen::map(rc::gen::inRange(0, 1000001),
                      [lo, hi](int k) { return lo + (hi - lo) * (k / 1000000.0); });
}

// A symmetric positive definite 2x2 or 3x3 noise covariance with sigmas in [lo, hi].
template <int M>
Eigen::Matrix<double, M, M> GenNoise(double lo, double hi) {
  Eigen::Matrix<double, M, M> L = Eigen::Matrix<double, M, M>::Zero();
  for (int i = 0; i < M; ++i) {
    L(i, i) = *GenReal(lo, hi);
    for (int j = 0; j < i; ++j) L(i, j) = *GenReal(-0.5 * lo, 0.5 * lo);
  }
  return L * L.transpose();
}

template <int N>
double MinEigenvalue(const Eigen::Matrix<double, N, N>& P) {
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>>(P, Eigen::EigenvaluesOnly)
      .eigenvalues()(0);
}

template <int N>
bool SymmetricPsd(const Eigen::Matrix<double, N, N>& P) {
  if (!P.allFinite()) return false;
  if ((P - P.transpose()).cwiseAbs().maxCoeff() != 0.0) return false;
  return MinEigenvalue<N>(P) >= -1e-9 * std::max(1.0, P.cwiseAbs().maxCoeff());
}

// Draws from N(0, Sigma).
template <int N>
Eigen::Matrix<double, N, 1> Draw(std::mt19937_64* rng, const Eigen::Matrix<double, N, N>& Sigma) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Matrix<double, N, 1> n;
  for (int i = 0; i < N; ++i) n(i) = normal(*rng);
  const Eigen::Matrix<double, N, N> L = Sigma.llt().matrixL();
  return L * n;
}

// Van Loan's exact discretisation of x_dot = A x + w, E[w w^T] = Qc delta: Q(tau) from
// exp([[-A, Qc], [0, A^T]] tau) (an independent check of the closed forms in kalman.cc).
template <int N>
Eigen::Matrix<double, N, N> VanLoanQ(const Eigen::Matrix<double, N, N>& A,
                                     const Eigen::Matrix<double, N, N>& Qc, double tau) {
  Eigen::Matrix<double, 2 * N, 2 * N> M = Eigen::Matrix<double, 2 * N, 2 * N>::Zero();
  M.template topLeftCorner<N, N>() = -A * tau;
  M.template topRightCorner<N, N>() = Qc * tau;
  M.template bottomRightCorner<N, N>() = A.transpose() * tau;
  const Eigen::Matrix<double, 2 * N, 2 * N> E = M.exp();
  const Eigen::Matrix<double, N, N> F = E.template bottomRightCorner<N, N>().transpose();
  return F * E.template topRightCorner<N, N>();
}

RelativeKfConfig NoGate(RelativeKfConfig c) {
  c.gate.enabled = false;
  return c;
}

// ------------------------------------------------------------------------------------------
// Chi-square distribution.

TEST_CASE("Kalman: chi-square quantiles match table values", "[core][estimation][kalman]") {
  // Reference values from mpmath (40 digits), by bisection on the regularised gamma:
  //   import mpmath as mp; mp.mp.dps = 40
  //   def q(p, k):
  //     lo, hi = mp.mpf(0), mp.mpf(10 * k + 200)
  //     for _ in range(200):
  //       mid = (lo + hi) / 2
  //       if mp.gammainc(mp.mpf(k) / 2, 0, mid / 2, regularized=True) < p: lo = mid
  //       else: hi = mid
  //     return (lo + hi) / 2
  // They agree with the printed tables (5.991, 7.815, 13.277, 241.058, ...).
  struct Row {
    int dof;
    double p;
    double x;
  };
  const Row rows[] = {
      {1, 0.95, 3.841458820694126},     {1, 0.05, 0.0039321400000195227},
      {2, 0.95, 5.991464547107982},     {2, 0.99, 9.2103403719761827},
      {3, 0.95, 7.81472790325118},      {3, 0.99, 11.344866730144372},
      {3, 0.05, 0.3518463177492714},    {3, 0.9973, 14.156252500540929},
      {4, 0.99, 13.276704135987625},    {4, 0.95, 9.4877290367811568},
      {10, 0.05, 3.94029913611906},     {10, 0.99, 23.20925115895436},
      {100, 0.99, 135.80672317102678},  {100, 0.025, 74.221927474923726},
      {200, 0.975, 241.05789550631092}, {200, 0.025, 162.72798250184628},
      {200, 0.005, 152.24099168737837}, {200, 0.995, 255.26415545152314},
      {400, 0.995, 476.60642674046335}, {50, 1e-10, 9.7711148758771271},
  };
  for (const Row& row : rows) {
    INFO("dof " << row.dof << ", p " << row.p);
    REQUIRE(std::abs(ChiSquareQuantile(row.p, row.dof) - row.x) <= 1e-11 * row.x);
  }
  // The 1-dof quantile is a squared normal quantile: 3 sigma <-> p = erf(3 / sqrt 2).
  REQUIRE(std::abs(ChiSquareQuantile(std::erf(3.0 / std::sqrt(2.0)), 1) - 9.0) < 1e-9);
  // The default gate probability 0.9973 on 2 dof: -2 ln(0.0027).
  REQUIRE(ChiSquareQuantile(0.9973, 2) == -2.0 * std::log1p(-0.9973));
}

TEST_CASE("Kalman: the chi-square CDF inverts the quantile", "[core][estimation][kalman]") {
  rc::prop("Cdf(Quantile(p, k), k) = p", [] {
    const int dof = *rc::gen::inRange(1, 400);
    const double p = *rc::gen::element(1e-10, 1e-4, 0.01, 0.5, 0.99, 1.0 - 1e-6, 1.0 - 1e-12,
                                       *GenReal(0.001, 0.999));
    const double x = ChiSquareQuantile(p, dof);
    RC_ASSERT(std::isfinite(x));
    RC_ASSERT(x > 0.0);
    const double cdf = ChiSquareCdf(x, dof);
    // Relative accuracy in the tail that is computed (the complement for p > 0.5).
    const double err =
        p > 0.5 ? std::abs((1.0 - cdf) - (1.0 - p)) / (1.0 - p) : std::abs(cdf - p) / p;
    RC_ASSERT(err < 1e-6);
  });
  REQUIRE(ChiSquareCdf(0.0, 3) == 0.0);
  REQUIRE(ChiSquareCdf(-1.0, 3) == 0.0);
  REQUIRE(std::abs(ChiSquareCdf(5.991464547107979, 2) - 0.95) < 1e-14);
}

TEST_CASE("Kalman: chi-square arguments are validated", "[core][estimation][kalman]") {
  REQUIRE_THROWS_AS(ChiSquareQuantile(0.0, 2), ParameterError);
  REQUIRE_THROWS_AS(ChiSquareQuantile(1.0, 3), ParameterError);
  REQUIRE_THROWS_AS(ChiSquareQuantile(kNaN, 3), ParameterError);
  REQUIRE_THROWS_AS(ChiSquareQuantile(0.5, 0), ParameterError);
  REQUIRE_THROWS_WITH(ChiSquareQuantile(1.5, 3), "chi_square.p = 1.5: must be in (0, 1)");
  REQUIRE_THROWS_AS(ChiSquareCdf(kNaN, 3), ParameterError);
}

// ------------------------------------------------------------------------------------------
// Configuration.

TEST_CASE("Kalman: bad configuration is rejected naming the field, the value and what is allowed",
          "[core][estimation][kalman]") {
  {
    RelativeKfConfig c;
    c.q_c = -1.0;
    REQUIRE_THROWS_WITH(RelativeKf(c), "filters.relative.q_c = -1: must be finite and >= 0");
    c = RelativeKfConfig{};
    c.q_e = kNaN;
    REQUIRE_THROWS_WITH(RelativeKf(c), "filters.relative.q_e = nan: must be finite and >= 0");
    c = RelativeKfConfig{};
    c.sign = 0;
    REQUIRE_THROWS_WITH(RelativeKf(c), Catch::StartsWith("filters.relative.sign = 0: must be +1"));
    c = RelativeKfConfig{};
    c.gate.probability = 1.0;
    REQUIRE_THROWS_WITH(RelativeKf(c), "filters.relative.gate.probability = 1: must be in (0, 1)");
    c.gate.enabled = false;  // validated even when the gate is off
    REQUIRE_THROWS_AS(RelativeKf(c), ParameterError);
  }
  {
    PathParameterKfConfig c;
    c.sigma_chi = 0.0;
    REQUIRE_THROWS_WITH(PathParameterKf(c), "filters.path.sigma_chi = 0: must be finite and > 0");
    c = PathParameterKfConfig{};
    c.q_w = -kInf;
    REQUIRE_THROWS_WITH(PathParameterKf(c), Catch::StartsWith("filters.path.q_w = -inf"));
    c = PathParameterKfConfig{};
    c.gate.probability = 0.0;
    REQUIRE_THROWS_WITH(PathParameterKf(c), Catch::StartsWith("filters.path.gate.probability"));
  }
  {
    LeaderEkfConfig c;
    c.gps_sigma = -0.5;
    REQUIRE_THROWS_WITH(LeaderEkf(c),
                        "filters.leader_ekf.gps_sigma = -0.5: must be finite and > 0");
    c = LeaderEkfConfig{};
    c.q_xy = kNaN;
    REQUIRE_THROWS_WITH(LeaderEkf(c), Catch::StartsWith("filters.leader_ekf.q_xy = nan"));
  }
  {
    RelativeKf kf{RelativeKfConfig{}};
    Matrix4d P0 = Matrix4d::Identity();
    P0(0, 1) = 0.5;  // not symmetric
    REQUIRE_THROWS_WITH(kf.Reset(0.0, Vector4d::Zero(), P0),
                        Catch::StartsWith("filters.relative.P0") && Catch::Contains("symmetric"));
    P0 = -Matrix4d::Identity();
    REQUIRE_THROWS_WITH(kf.Reset(0.0, Vector4d::Zero(), P0),
                        Catch::Contains("positive semidefinite"));
    REQUIRE_THROWS_WITH(kf.Reset(kNaN, Vector4d::Zero(), Matrix4d::Identity()),
                        Catch::StartsWith("filters.relative.t0"));
    REQUIRE_THROWS_WITH(kf.Reset(0.0, Vector4d::Constant(kNaN), Matrix4d::Identity()),
                        Catch::StartsWith("filters.relative.x0[0]"));
  }
  REQUIRE(ToString(FusionResult::kFused) == "fused");
  REQUIRE(ToString(FusionResult::kRejectedOutlier) == "rejected_outlier");
  REQUIRE(ToString(FusionResult::kTooOld) == "too_old");
  REQUIRE(ToString(FusionResult::kFromFuture) == "from_future");
  REQUIRE(ToString(FusionResult::kNotFinite) == "not_finite");
  REQUIRE(ToString(FusionResult::kNotApplicable) == "not_applicable");
}

// ------------------------------------------------------------------------------------------
// Models and discretisation.

TEST_CASE("Kalman: Predict is the exact discretisation (F(tau), Van Loan's Q(tau))",
          "[core][estimation][kalman]") {
  for (int sign : {1, -1}) {
    RelativeKfConfig config;
    config.sign = sign;
    config.q_e = 0.03;
    config.q_c = 2e-4;
    RelativeKf kf(config);
    Vector4d x0(1.0, -2.0, 0.3, -0.1);
    Matrix4d P0 = Matrix4d::Identity();
    P0(0, 2) = P0(2, 0) = 0.2;
    kf.Reset(0.0, x0, P0);
    const Vector2<double> z(0.4, -0.7);
    const double tau = 3.7;
    REQUIRE(kf.Predict(0.0, z, tau));
    Matrix4d A = Matrix4d::Zero();
    A(0, 2) = A(1, 3) = sign;
    Matrix4d Qc = Matrix4d::Zero();
    Qc.diagonal() << config.q_e, config.q_e, config.q_c, config.q_c;
    const Matrix4d F = (A * tau).exp();
    Vector4d x_expected = F * x0;
    x_expected.head<2>() += tau * z;
    const Matrix4d P_expected = F * P0 * F.transpose() + VanLoanQ<4>(A, Qc, tau);
    REQUIRE((kf.state() - x_expected).cwiseAbs().maxCoeff() < 1e-14);
    REQUIRE((kf.covariance() - P_expected).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE(kf.time() == tau);
  }
  {
    PathParameterKfConfig config;
    config.q_V = 1e-3;
    config.q_chi = 2e-3;
    config.q_w = 3e-4;
    PathParameterKf kf(config);
    const Eigen::Vector3d x0(1.2, 0.5, 0.05);
    kf.Reset(x0, Eigen::Matrix3d::Identity() * 0.1);
    const double tau = 4.2;
    REQUIRE(kf.Predict(tau));
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    A(1, 2) = 1.0;
    const Eigen::Matrix3d Qc = Eigen::Vector3d(config.q_V, config.q_chi, config.q_w).asDiagonal();
    const Eigen::Matrix3d F = (A * tau).exp();
    REQUIRE(std::abs(kf.chi() - (0.5 + 0.05 * tau)) < 1e-15);
    REQUIRE(kf.V() == 1.2);
    REQUIRE(kf.w() == 0.05);
    const Eigen::Matrix3d P_expected =
        F * (0.1 * Eigen::Matrix3d::Identity()) * F.transpose() + VanLoanQ<3>(A, Qc, tau);
    REQUIRE((kf.covariance() - P_expected).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("Kalman: the path-parameter KF wraps chi and its innovation across +-pi",
          "[core][estimation][kalman]") {
  PathParameterKfConfig config;
  PathParameterKf kf(config);
  kf.Reset(Eigen::Vector3d(0.3, math::kPi - 0.01, 0.01), Eigen::Matrix3d::Identity() * 0.01);
  for (int k = 0; k < 10; ++k) kf.Predict(kH);  // chi passes pi
  REQUIRE(kf.chi() < -math::kPi + 0.02);
  REQUIRE(kf.chi() >= -math::kPi);
  // A broadcast on the other side of the cut: the innovation is +0.01 rad, not -2 pi.
  const double chi_before = kf.chi();
  const Eigen::Vector3d z(0.3, math::WrapToPi(chi_before + 0.01) + 2.0 * math::kPi, 0.01);
  REQUIRE(kf.UpdateBroadcast(0.0, z) == FusionResult::kFused);
  REQUIRE(std::abs(math::WrapToPi(kf.chi() - chi_before)) < 0.011);
  REQUIRE(kf.chi() >= -math::kPi);
  REQUIRE(kf.chi() < math::kPi);
}

TEST_CASE("Kalman: an ungated velocity measurement gets through where the gate rejects it",
          "[core][estimation][kalman]") {
  // A confident current estimate (sigma 5 mm/s) and a measurement 0.2 m/s away (a current
  // step, seen by another vehicle's DVL): 28 sigma, far outside the 0.9973 gate.
  RelativeKfConfig config;
  RelativeKf kf(config);
  Matrix4d P0 = Matrix4d::Identity() * 0.01;
  P0.bottomRightCorner<2, 2>() = Matrix2<double>::Identity() * 2.5e-5;
  kf.Reset(0.0, Vector4d::Zero(), P0);
  const Vector2<double> y(0.2, 0.0);
  const Matrix2<double> R = Matrix2<double>::Identity() * 2.5e-5;
  REQUIRE(kf.UpdateVelocity(y, R) == FusionResult::kRejectedOutlier);
  REQUIRE(kf.c() == Vector2<double>::Zero());
  REQUIRE(kf.UpdateVelocity(y, R, /*gated=*/false) == FusionResult::kFused);
  // Equal variances: the estimate moves half way, and its variance halves.
  REQUIRE(std::abs(kf.c()(0) - 0.1) < 1e-12);
  REQUIRE(std::abs(kf.covariance()(2, 2) - 1.25e-5) < 1e-12);
  REQUIRE(kf.counters().rejected_outlier == 1);
  REQUIRE(kf.counters().fused == 1);
  // Still validated: a non-finite value is not fused, ungated or not.
  REQUIRE(kf.UpdateVelocity(Vector2<double>(std::nan(""), 0.0), R, false) ==
          FusionResult::kNotFinite);
  REQUIRE(std::abs(kf.c()(0) - 0.1) < 1e-12);
}

TEST_CASE("Kalman: a lower-segment filter does not take DVL measurements",
          "[core][estimation][kalman]") {
  RelativeKfConfig config;
  config.sign = -1;
  RelativeKf kf(config);
  kf.Reset(0.0, Vector4d::Zero(), Matrix4d::Identity());
  REQUIRE(kf.UpdateVelocity(Vector2<double>(0.1, 0.1), Matrix2<double>::Identity() * 1e-4) ==
          FusionResult::kNotApplicable);
  REQUIRE(kf.counters().not_applicable == 1);
  REQUIRE(kf.state() == Vector4d::Zero());
  // e_dot = z - d on the lower segment.
  kf.Reset(0.0, Vector4d(0.0, 0.0, 0.5, 0.0), Matrix4d::Identity());
  kf.Predict(0.0, Vector2<double>(1.0, 0.0), 2.0);
  REQUIRE(std::abs(kf.e()(0) - 1.0) < 1e-15);
}

// ------------------------------------------------------------------------------------------
// Delayed fusion = undelayed fusion at the time of validity.

struct Fix {
  double t_valid;
  int deliver_step;  // delivered right after the Predict that ends at step deliver_step
  int index;
  Vector2<double> y;
  Matrix2<double> R;
};

TEST_CASE(
    "Kalman: RelativeKf fuses delayed fixes as the undelayed filter fed them at their time "
    "of validity",
    "[core][estimation][kalman]") {
  rc::prop("delayed == undelayed", [] {
    const int steps = *rc::gen::inRange(10, 220);
    RelativeKfConfig config;
    config.sign = *rc::gen::element(1, -1);
    config.q_e = *GenReal(1e-4, 0.1);
    config.q_c = *GenReal(1e-7, 1e-3);
    config.gate.enabled = false;  // gate decisions could differ with the information available
    const double t0 = *GenReal(-50.0, 50.0);
    auto t_of = [t0](int k) { return t0 + kH * k; };

    std::vector<Fix> fixes;
    const int n_fixes = *rc::gen::inRange(1, 25);
    for (int i = 0; i < n_fixes; ++i) {
      const int step = *rc::gen::inRange(0, steps);  // validity in [t_step, t_step+1)
      const double frac = *rc::gen::element(0.0, 0.0, 0.25, *GenReal(0.0, 0.999));
      const int earliest = frac > 0.0 ? step + 1 : step;
      const int delay = *rc::gen::inRange(0, 60);  // up to 12 s, overlapping fixes
      Fix f{t_of(step) + frac * kH, std::min(steps, std::max(1, earliest + delay)), i,
            Vector2<double>(*GenReal(-20.0, 20.0), *GenReal(-20.0, 20.0)), GenNoise<2>(0.05, 2.0)};
      fixes.push_back(f);
    }
    // DVL fixes (upper segment only) at some step boundaries, fresh in both filters.
    std::vector<int> dvl_steps;
    if (config.sign == 1) {
      const int n_dvl = *rc::gen::inRange(0, 10);
      for (int i = 0; i < n_dvl; ++i) dvl_steps.push_back(*rc::gen::inRange(1, steps + 1));
    }
    const Vector2<double> dvl_y(0.1, -0.2);
    const Matrix2<double> dvl_R = Matrix2<double>::Identity() * 4e-4;
    std::vector<Vector2<double>> z(static_cast<std::size_t>(steps));
    for (auto& zk : z) zk = Vector2<double>(*GenReal(-1.0, 1.0), *GenReal(-1.0, 1.0));
    const Vector4d x0(1.0, -1.0, 0.0, 0.0);
    const Matrix4d P0 = Vector4d(4.0, 4.0, 0.25, 0.25).asDiagonal();

    // Delayed: Predict, then the DVL, then the fixes delivered at this step (in list order).
    auto delayed = std::make_unique<RelativeKf>(config);
    delayed->Reset(t_of(0), x0, P0);
    for (const Fix& f : fixes) {
      if (f.deliver_step == 0)
        RC_ASSERT(delayed->UpdatePosition(f.t_valid, f.y, f.R) == FusionResult::kFused);
    }
    for (int k = 0; k < steps; ++k) {
      RC_ASSERT(delayed->Predict(t_of(k), z[static_cast<std::size_t>(k)], kH));
      for (int s : dvl_steps) {
        if (s == k + 1) RC_ASSERT(delayed->UpdateVelocity(dvl_y, dvl_R) == FusionResult::kFused);
      }
      for (const Fix& f : fixes) {
        if (f.deliver_step == k + 1) {
          RC_ASSERT(delayed->UpdatePosition(f.t_valid, f.y, f.R) == FusionResult::kFused);
        }
      }
    }

    // Undelayed: every fix at its time of validity, steps split there; at a step boundary the
    // DVL first, then the fixes valid there by arrival (as the delayed filter's log orders them).
    std::vector<Fix> by_time = fixes;
    std::stable_sort(by_time.begin(), by_time.end(), [](const Fix& a, const Fix& b) {
      if (a.t_valid != b.t_valid) return a.t_valid < b.t_valid;
      return a.deliver_step < b.deliver_step;
    });
    auto reference = std::make_unique<RelativeKf>(config);
    reference->Reset(t_of(0), x0, P0);
    std::size_t next = 0;
    auto fuse_valid_until = [&](double t_limit) {
      while (next < by_time.size() && by_time[next].t_valid <= t_limit) {
        const Fix& f = by_time[next++];
        RC_ASSERT(reference->UpdatePosition(reference->time(), f.y, f.R) == FusionResult::kFused);
      }
    };
    fuse_valid_until(t_of(0));
    for (int k = 0; k < steps; ++k) {
      const Vector2<double>& zk = z[static_cast<std::size_t>(k)];
      double t = t_of(k);
      while (next < by_time.size() && by_time[next].t_valid < t_of(k) + kH - 1e-9) {
        const double tv = by_time[next].t_valid;
        reference->Predict(t, zk, tv - t);
        t = tv;
        fuse_valid_until(tv);
      }
      reference->Predict(t, zk, t_of(k) + kH - t);
      for (int s : dvl_steps) {
        if (s == k + 1) RC_ASSERT(reference->UpdateVelocity(dvl_y, dvl_R) == FusionResult::kFused);
      }
      fuse_valid_until(t_of(k + 1) + 1e-9);
    }
    RC_ASSERT(next == by_time.size());

    const double dx = (delayed->state() - reference->state()).cwiseAbs().maxCoeff();
    const double dP = (delayed->covariance() - reference->covariance()).cwiseAbs().maxCoeff();
    const double scale_x = std::max(1.0, reference->state().cwiseAbs().maxCoeff());
    const double scale_P = std::max(1.0, reference->covariance().cwiseAbs().maxCoeff());
    RC_LOG() << "dx " << dx << " dP " << dP;
    RC_ASSERT(dx <= 1e-12 * scale_x);
    RC_ASSERT(dP <= 1e-12 * scale_P);
    RC_ASSERT(delayed->counters().fused == static_cast<long>(fixes.size() + dvl_steps.size()));
    RC_ASSERT(std::abs(delayed->time() - reference->time()) < 1e-9);
  });
}

TEST_CASE(
    "Kalman: PathParameterKf fuses delayed broadcasts as the undelayed filter fed them at "
    "their time of validity",
    "[core][estimation][kalman]") {
  rc::prop("delayed == undelayed", [] {
    const int steps = *rc::gen::inRange(10, 200);
    PathParameterKfConfig config;
    config.q_V = *GenReal(1e-7, 1e-3);
    config.q_chi = *GenReal(1e-7, 1e-3);
    config.q_w = *GenReal(1e-8, 1e-4);
    config.gate.enabled = false;
    struct Broadcast {
      double t_valid;
      int deliver_step;
      Eigen::Vector3d z;
      Eigen::Matrix3d R;
    };
    std::vector<Broadcast> broadcasts;
    const int n = *rc::gen::inRange(1, 20);
    for (int i = 0; i < n; ++i) {
      const int step = *rc::gen::inRange(0, steps);
      const double frac = *rc::gen::element(0.0, 0.5, *GenReal(0.0, 0.999));
      const int earliest = frac > 0.0 ? step + 1 : step;
      const int delay = *rc::gen::inRange(0, 50);
      broadcasts.push_back({kH * step + frac * kH, std::min(steps, std::max(1, earliest + delay)),
                            Eigen::Vector3d(*GenReal(0.0, 2.0), *GenReal(-math::kPi, math::kPi),
                                            *GenReal(-0.1, 0.1)),
                            GenNoise<3>(0.005, 0.1)});
    }
    const Eigen::Vector3d x0(1.0, 3.0, 0.05);  // chi near pi: wraps in some runs
    const Eigen::Matrix3d P0 = Eigen::Vector3d(1.0, 0.5, 0.01).asDiagonal();

    auto delayed = std::make_unique<PathParameterKf>(config);
    delayed->Reset(x0, P0);
    for (int k = 0; k < steps; ++k) {
      RC_ASSERT(delayed->Predict(kH));
      for (const Broadcast& b : broadcasts) {
        if (b.deliver_step == k + 1) {
          RC_ASSERT(delayed->UpdateBroadcast(delayed->time() - b.t_valid, b.z, b.R) ==
                    FusionResult::kFused);
        }
      }
    }
    std::vector<Broadcast> by_time = broadcasts;
    std::stable_sort(by_time.begin(), by_time.end(), [](const Broadcast& a, const Broadcast& b) {
      if (a.t_valid != b.t_valid) return a.t_valid < b.t_valid;
      return a.deliver_step < b.deliver_step;
    });
    auto reference = std::make_unique<PathParameterKf>(config);
    reference->Reset(x0, P0);
    std::size_t next = 0;
    for (int k = 0; k <= steps; ++k) {
      // Fuse what is valid in [t_k, t_k+1), splitting the step at each time of validity.
      double t = reference->time();
      while (next < by_time.size() && by_time[next].t_valid < kH * (k + 1) - 1e-9) {
        if (by_time[next].t_valid > t + 1e-9) {
          reference->Predict(by_time[next].t_valid - t);
          t = reference->time();
        }
        RC_ASSERT(reference->UpdateBroadcast(0.0, by_time[next].z, by_time[next].R) ==
                  FusionResult::kFused);
        ++next;
      }
      if (k < steps) reference->Predict(kH * (k + 1) - reference->time());
    }
    RC_ASSERT(next == by_time.size());
    const Eigen::Vector3d d = delayed->state() - reference->state();
    RC_LOG() << "d " << d.transpose();
    RC_ASSERT(std::abs(d(0)) < 1e-12 * std::max(1.0, std::abs(reference->V())));
    RC_ASSERT(std::abs(math::WrapToPi(d(1))) < 1e-12 * 4.0);
    RC_ASSERT(std::abs(d(2)) < 1e-12);
    const double dP = (delayed->covariance() - reference->covariance()).cwiseAbs().maxCoeff();
    RC_ASSERT(dP < 1e-12 * std::max(1.0, reference->covariance().cwiseAbs().maxCoeff()));
    RC_ASSERT(delayed->counters().fused == n);
  });
}

TEST_CASE("Kalman: a delayed fix changes the current estimate as if it had come on time",
          "[core][estimation][kalman]") {
  // Not fusing it as fresh matters: a fix valid 5 s ago, taken as fresh, biases e by
  // (about) the 5 s of motion.
  RelativeKf delayed(NoGate(RelativeKfConfig{}));
  RelativeKf fresh_wrongly(NoGate(RelativeKfConfig{}));
  const Matrix4d P0 = Vector4d(1.0, 1.0, 0.01, 0.01).asDiagonal();
  delayed.Reset(0.0, Vector4d::Zero(), P0);
  fresh_wrongly.Reset(0.0, Vector4d::Zero(), P0);
  const Vector2<double> z(1.0, 0.0);  // closing at 1 m/s
  for (int k = 0; k < 50; ++k) {
    delayed.Predict(kH * k, z, kH);
    fresh_wrongly.Predict(kH * k, z, kH);
  }
  // The truth: e(t) = t [1, 0]. A perfect fix valid at t = 5 s, delivered at 10 s.
  const Matrix2<double> R = Matrix2<double>::Identity() * 1e-4;
  REQUIRE(delayed.UpdatePosition(5.0, Vector2<double>(5.0, 0.0), R) == FusionResult::kFused);
  REQUIRE(fresh_wrongly.UpdatePosition(10.0, Vector2<double>(5.0, 0.0), R) == FusionResult::kFused);
  REQUIRE(std::abs(delayed.e()(0) - 10.0) < 0.01);
  REQUIRE(std::abs(fresh_wrongly.e()(0) - 5.0) < 0.01);
}

// ------------------------------------------------------------------------------------------
// NEES consistency (seeded Monte Carlo).

struct NeesSetup {
  int sign{1};
  bool dvl{false};
  double understate_R{1.0};  // the filter is told R / understate_R
};

// Sums of NEES over the runs at the checked steps, for a truth drawn from the filter's own
// model with process and measurement noise at the stated covariances.
std::vector<double> RunNees(const NeesSetup& setup, int runs, const std::vector<int>& check_steps) {
  RelativeKfConfig config;
  config.sign = setup.sign;
  config.q_e = 0.01;
  config.q_c = 1e-5;
  config.gate.enabled = false;
  const double s = setup.sign;
  const int steps = check_steps.back();
  Matrix4d F = Matrix4d::Identity();
  F(0, 2) = F(1, 3) = s * kH;
  Matrix4d A = Matrix4d::Zero();
  A(0, 2) = A(1, 3) = s;
  Matrix4d Qc = Matrix4d::Zero();
  Qc.diagonal() << config.q_e, config.q_e, config.q_c, config.q_c;
  const Matrix4d Qd = VanLoanQ<4>(A, Qc, kH);
  const Matrix4d P0 = Vector4d(1.0, 1.0, 0.04, 0.04).asDiagonal();
  Matrix2<double> R_usbl;
  R_usbl << 0.09, 0.03, 0.03, 0.16;
  const Matrix2<double> R_dvl = Matrix2<double>::Identity() * 4e-4;

  std::vector<double> sums(check_steps.size(), 0.0);
  auto kf = std::make_unique<RelativeKf>(config);
  for (int run = 0; run < runs; ++run) {
    std::mt19937_64 rng(0x6E455301ull + static_cast<unsigned long long>(run) * 7919ull);
    std::uniform_int_distribution<int> delay_steps(1, 15);
    Vector4d truth = Draw<4>(&rng, P0);
    kf->Reset(0.0, Vector4d::Zero(), P0);
    struct Pending {
      int deliver;
      double t_valid;
      Vector2<double> y;
    };
    std::vector<Pending> pending;
    std::size_t check = 0;
    for (int k = 0; k < steps; ++k) {
      const double t = kH * k;
      const Vector2<double> z(0.5 * std::cos(0.05 * t), 0.5 * std::sin(0.05 * t));
      truth = (F * truth).eval();
      truth.head<2>() += kH * z;
      truth += Draw<4>(&rng, Qd);
      kf->Predict(t, z, kH);
      const int now = k + 1;
      if (now % 25 == 0) {  // a USBL fix per 5 s TDMA cycle, delivered 0.2 to 3 s later
        pending.push_back(
            {now + delay_steps(rng), kH * now, truth.head<2>() + Draw<2>(&rng, R_usbl)});
      }
      if (setup.dvl && now % 5 == 0) {
        kf->UpdateVelocity(truth.tail<2>() + Draw<2>(&rng, R_dvl), R_dvl / setup.understate_R);
      }
      for (const Pending& p : pending) {
        if (p.deliver == now) kf->UpdatePosition(p.t_valid, p.y, R_usbl / setup.understate_R);
      }
      if (check < check_steps.size() && now == check_steps[check]) {
        const Vector4d err = truth - kf->state();
        sums[check] += err.dot(kf->covariance().llt().solve(err));
        ++check;
      }
    }
  }
  return sums;
}

void RequireNeesConsistent(const NeesSetup& setup, int runs) {
  const std::vector<int> check_steps{150, 300, 450, 600};  // t = 30, 60, 90, 120 s
  const std::vector<double> sums = RunNees(setup, runs, check_steps);
  // Two-sided 99% bounds on the sum of NEES, chi-square with 4 N dof.
  const double lo = ChiSquareQuantile(0.005, 4 * runs);
  const double hi = ChiSquareQuantile(0.995, 4 * runs);
  for (std::size_t i = 0; i < sums.size(); ++i) {
    INFO("sign " << setup.sign << ", dvl " << setup.dvl << ", step " << check_steps[i]
                 << ": average NEES " << sums[i] / runs << ", bounds [" << lo / runs << ", "
                 << hi / runs << "]");
    REQUIRE(sums[i] >= lo);
    REQUIRE(sums[i] <= hi);
  }
  // Negative control: the same runs with R under-stated 10x must fail, above the bound.
  NeesSetup bad = setup;
  bad.understate_R = 10.0;
  const std::vector<double> bad_sums = RunNees(bad, runs, check_steps);
  for (std::size_t i = 0; i < bad_sums.size(); ++i) {
    INFO("negative control, step " << check_steps[i] << ": average NEES " << bad_sums[i] / runs);
    REQUIRE(bad_sums[i] > hi);
  }
}

TEST_CASE(
    "Kalman: RelativeKf is NEES-consistent over a seeded Monte Carlo (100 runs), and fails "
    "with R under-stated 10x",
    "[core][estimation][kalman]") {
  RequireNeesConsistent({1, false, 1.0}, 100);
  RequireNeesConsistent({-1, false, 1.0}, 100);
  RequireNeesConsistent({1, true, 1.0}, 100);
}

TEST_CASE("Kalman: RelativeKf NEES over 1000 runs", "[core][estimation][kalman][.slow]") {
  RequireNeesConsistent({1, false, 1.0}, 1000);
  RequireNeesConsistent({-1, false, 1.0}, 1000);
  RequireNeesConsistent({1, true, 1.0}, 1000);
}

// ------------------------------------------------------------------------------------------
// The gate.

TEST_CASE(
    "Kalman: the chi-square gate rejects a 20-sigma outlier, fuses a normal fix, and fuses "
    "everything when disabled",
    "[core][estimation][kalman]") {
  const Matrix4d P0 = Vector4d(0.04, 0.04, 0.01, 0.01).asDiagonal();
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.01;
  const double sigma = std::sqrt(0.04 + 0.01);  // of the innovation, per axis
  for (bool delayed : {false, true}) {
    INFO("delayed " << delayed);
    RelativeKf kf{RelativeKfConfig{}};
    kf.Reset(0.0, Vector4d::Zero(), P0);
    double t_fix = 0.0;
    if (delayed) {
      for (int k = 0; k < 10; ++k) kf.Predict(kH * k, Vector2<double>::Zero(), kH);
      t_fix = 1.0;
    }
    const Vector4d before = kf.state();
    const Matrix4d P_before = kf.covariance();
    REQUIRE(kf.UpdatePosition(t_fix, Vector2<double>(20.0 * sigma * 1.5, 0.0), R) ==
            FusionResult::kRejectedOutlier);
    REQUIRE(kf.counters().rejected_outlier == 1);
    REQUIRE(kf.state() == before);
    REQUIRE(kf.covariance() == P_before);
    REQUIRE(kf.last_nis() > 11.83);
    REQUIRE(kf.UpdatePosition(t_fix, Vector2<double>(0.5 * sigma, -0.5 * sigma), R) ==
            FusionResult::kFused);
    REQUIRE(kf.counters().fused == 1);
    REQUIRE(kf.last_nis() < 1.0);
  }
  {
    RelativeKf kf(NoGate(RelativeKfConfig{}));
    kf.Reset(0.0, Vector4d::Zero(), P0);
    REQUIRE(kf.UpdatePosition(0.0, Vector2<double>(20.0 * sigma, 0.0), R) == FusionResult::kFused);
    REQUIRE(kf.counters().fused == 1);
    REQUIRE(kf.counters().rejected_outlier == 0);
  }
  {
    // The default threshold: just inside 11.83 is fused, just outside rejected.
    RelativeKf kf{RelativeKfConfig{}};
    kf.Reset(0.0, Vector4d::Zero(), Vector4d(0.04, 0.04, 0.01, 0.01).asDiagonal());
    const double threshold = -2.0 * std::log1p(-0.9973);
    const double r_in = std::sqrt(threshold * 0.999) * sigma;
    const double r_out = std::sqrt(threshold * 1.001) * sigma;
    REQUIRE(kf.UpdatePosition(0.0, Vector2<double>(r_out, 0.0), R) ==
            FusionResult::kRejectedOutlier);
    REQUIRE(kf.UpdatePosition(0.0, Vector2<double>(r_in, 0.0), R) == FusionResult::kFused);
  }
  {
    PathParameterKf kf{PathParameterKfConfig{}};
    kf.Reset(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Matrix3d::Identity() * 1e-4);
    REQUIRE(kf.UpdateBroadcast(0.0, Eigen::Vector3d(0.3 + 20 * 0.025, 0.0, 0.0)) ==
            FusionResult::kRejectedOutlier);
    REQUIRE(kf.UpdateBroadcast(0.0, Eigen::Vector3d(0.31, 0.005, 0.0)) == FusionResult::kFused);
    REQUIRE(kf.counters().rejected_outlier == 1);
  }
  {
    LeaderEkf ekf{LeaderEkfConfig{}};
    Vector5d x0;
    x0 << 1.0, 0.0, 0.0, 0.0, 0.0;
    ekf.Reset(x0, Matrix5d::Identity() * 0.25);
    const double gps_sigma = std::sqrt(0.25 + 0.25);
    REQUIRE(ekf.UpdateGps(Vector2<double>(20.0 * gps_sigma, 0.0)) ==
            FusionResult::kRejectedOutlier);
    REQUIRE(ekf.UpdateGps(Vector2<double>(0.3, -0.2)) == FusionResult::kFused);
    REQUIRE(ekf.counters().rejected_outlier == 1);
    REQUIRE(ekf.counters().fused == 1);
  }
}

// ------------------------------------------------------------------------------------------
// The leader's EKF (6.16)-(6.19).

TEST_CASE("Kalman: the leader's EKF recovers V, chi and w on an arc from 1 Hz GPS",
          "[core][estimation][kalman]") {
  const double V = 1.5;
  const double chi0 = 0.3;
  const double w = 0.02;  // a 75 m turn radius
  auto truth_xy = [&](double t) {
    return Vector2<double>(V / w * (std::sin(chi0 + w * t) - std::sin(chi0)),
                           -V / w * (std::cos(chi0 + w * t) - std::cos(chi0)));
  };
  for (unsigned seed : {1u, 2u, 3u}) {
    INFO("seed " << seed);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> gps(0.0, 0.5);
    LeaderEkf ekf{LeaderEkfConfig{}};
    Vector5d x0;
    x0 << 1.0, 0.0, 0.0, truth_xy(0.0)(0) + gps(rng), truth_xy(0.0)(1) + gps(rng);
    ekf.Reset(x0, Vector5d(1.0, 0.5, 1e-3, 1.0, 1.0).asDiagonal());
    double max_late_chi_error = 0.0;
    double sum_late_chi_error2 = 0.0;
    int late = 0;
    for (int k = 1; k <= 1500; ++k) {  // 300 s at 5 Hz
      REQUIRE(ekf.Predict(kH));
      const double t = kH * k;
      if (k % 5 == 0) {
        const Vector2<double> xy = truth_xy(t) + Vector2<double>(gps(rng), gps(rng));
        const FusionResult r = ekf.UpdateGps(xy);
        REQUIRE((r == FusionResult::kFused || r == FusionResult::kRejectedOutlier));
      }
      if (t > 150.0) {
        const double chi_error = std::abs(math::WrapToPi(ekf.chi() - (chi0 + w * t)));
        max_late_chi_error = std::max(max_late_chi_error, chi_error);
        sum_late_chi_error2 += chi_error * chi_error;
        ++late;
      }
      REQUIRE(SymmetricPsd<5>(ekf.covariance()));
    }
    const double t_end = kH * 1500;
    REQUIRE(std::abs(ekf.V() - V) < 0.05);
    // The EKF's own standard deviations at the end: about 0.039 rad on chi, so the course
    // error stays within 3 sigma and its RMS near 0.02 rad.
    REQUIRE(std::sqrt(ekf.covariance()(1, 1)) < 0.05);
    REQUIRE(std::abs(ekf.w() - w) < 0.005);
    REQUIRE(max_late_chi_error < 0.12);
    REQUIRE(std::sqrt(sum_late_chi_error2 / late) < 0.035);
    REQUIRE((ekf.position() - truth_xy(t_end)).norm() < 0.6);
    REQUIRE(ekf.counters().fused >= 295);
  }
}

// ------------------------------------------------------------------------------------------
// Observability, and the DVL.

struct CurrentRun {
  std::vector<double> error;  // |c_hat - Vc| at each step
  std::vector<double> var_c;  // trace of the c block of P
};

// A follower keeping station in a constant current; the truth's e has the filter's stated
// process noise (q_e: sway, surge error), USBL fixes every 5 s delivered 1.6 s late.
CurrentRun RunCurrent(bool dvl, unsigned seed) {
  const Vector2<double> Vc(0.25, -0.15);
  const RelativeKfConfig config;
  RelativeKf kf(config);
  kf.Reset(0.0, Vector4d(2.0, -3.0, 0.0, 0.0), Vector4d(4.0, 4.0, 0.25, 0.25).asDiagonal());
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> usbl(0.0, 0.2);
  std::normal_distribution<double> dvl_noise(0.0, 0.02);
  std::normal_distribution<double> process(0.0, std::sqrt(config.q_e * kH));
  Vector2<double> e(0.0, 0.0);
  CurrentRun out;
  struct Pending {
    int deliver;
    double t;
    Vector2<double> y;
  };
  std::vector<Pending> pending;
  for (int k = 0; k < 1500; ++k) {  // 300 s
    const double t = kH * k;
    // z = R(psi)[u, 0] - pL_dot, slowly varying.
    const Vector2<double> z(-0.2 + 0.1 * std::sin(0.02 * t), 0.1 * std::cos(0.03 * t));
    e += kH * (z + Vc) + Vector2<double>(process(rng), process(rng));
    kf.Predict(t, z, kH);
    const int now = k + 1;
    if (now % 25 == 0)
      pending.push_back({now + 8, kH * now, e + Vector2<double>(usbl(rng), usbl(rng))});
    for (const Pending& p : pending) {
      if (p.deliver == now) kf.UpdatePosition(p.t, p.y, Matrix2<double>::Identity() * 0.04);
    }
    if (dvl && now % 5 == 0) {
      kf.UpdateVelocity(Vc + Vector2<double>(dvl_noise(rng), dvl_noise(rng)),
                        Matrix2<double>::Identity() * 4e-4);
    }
    out.error.push_back((kf.c() - Vc).norm());
    out.var_c.push_back(kf.covariance()(2, 2) + kf.covariance()(3, 3));
  }
  return out;
}

TEST_CASE(
    "Kalman: the current is observable from delayed position fixes alone, and the DVL "
    "improves its estimate",
    "[core][estimation][kalman]") {
  const int runs = 20;
  const std::size_t checked[] = {49, 149, 299, 1499};  // t = 10, 30, 60, 300 s
  double ms_without[4] = {0, 0, 0, 0};
  double ms_with[4] = {0, 0, 0, 0};
  double ms_without_all = 0.0;
  double ms_with_all = 0.0;
  for (int run = 0; run < runs; ++run) {
    const CurrentRun without = RunCurrent(false, 100u + static_cast<unsigned>(run));
    const CurrentRun with = RunCurrent(true, 100u + static_cast<unsigned>(run));
    INFO("run " << run);
    REQUIRE(without.error.front() > 0.25);
    REQUIRE(without.error.back() < 0.06);  // converged from fixes alone (from 0.29 m/s)
    REQUIRE(with.error.back() < 0.03);
    for (std::size_t k = 25; k < without.var_c.size(); ++k) {
      REQUIRE(with.var_c[k] < without.var_c[k]);
    }
    REQUIRE(without.var_c.back() < 0.01 * without.var_c.front());
    for (int i = 0; i < 4; ++i) {
      ms_without[i] += without.error[checked[i]] * without.error[checked[i]] / runs;
      ms_with[i] += with.error[checked[i]] * with.error[checked[i]] / runs;
    }
    for (std::size_t k = 0; k < with.error.size(); ++k) {
      ms_without_all += without.error[k] * without.error[k];
      ms_with_all += with.error[k] * with.error[k];
    }
  }
  for (int i = 0; i < 4; ++i) {
    INFO("RMS |c error| at step " << checked[i] + 1 << ": without DVL " << std::sqrt(ms_without[i])
                                  << ", with " << std::sqrt(ms_with[i]));
    REQUIRE(std::sqrt(ms_with[i]) < 0.5 * std::sqrt(ms_without[i]));
  }
  REQUIRE(ms_with_all < 0.25 * ms_without_all);
}

// ------------------------------------------------------------------------------------------
// Bad inputs, PSD, no NaN.

TEST_CASE("Kalman: NaN, future and too-old fixes are reported, counted and not fused",
          "[core][estimation][kalman]") {
  RelativeKf kf{RelativeKfConfig{}};
  kf.Reset(10.0, Vector4d::Zero(), Matrix4d::Identity());
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.01;
  REQUIRE(kf.UpdatePosition(9.0, Vector2<double>::Zero(), R) == FusionResult::kTooOld);  // < Reset
  for (int k = 0; k < 300; ++k) kf.Predict(10.0 + kH * k, Vector2<double>(0.1, 0.0), kH);
  const Vector4d x = kf.state();
  const Matrix4d P = kf.covariance();
  REQUIRE(kf.UpdatePosition(kNaN, Vector2<double>::Zero(), R) == FusionResult::kNotFinite);
  REQUIRE(kf.UpdatePosition(50.0, Vector2<double>(kNaN, 0.0), R) == FusionResult::kNotFinite);
  REQUIRE(kf.UpdatePosition(50.0, Vector2<double>(0.0, kInf), R) == FusionResult::kNotFinite);
  REQUIRE(kf.UpdatePosition(50.0, Vector2<double>::Zero(), R * kNaN) == FusionResult::kNotFinite);
  REQUIRE(kf.UpdatePosition(50.0, Vector2<double>::Zero(), -R) == FusionResult::kNotFinite);
  REQUIRE(kf.UpdatePosition(kf.time() + 0.5, Vector2<double>::Zero(), R) ==
          FusionResult::kFromFuture);
  // 300 steps at 5 Hz with 256 kept: fixes before t = 10 + 44 * 0.2 are too old.
  REQUIRE(std::abs(kf.history_start() - (10.0 + kH * 44)) < 1e-9);
  REQUIRE(kf.UpdatePosition(kf.history_start() - 0.1, Vector2<double>::Zero(), R) ==
          FusionResult::kTooOld);
  REQUIRE(kf.UpdateVelocity(Vector2<double>(kNaN, 0.0), R) == FusionResult::kNotFinite);
  REQUIRE(kf.state() == x);
  REQUIRE(kf.covariance() == P);
  const FilterCounters& c = kf.counters();
  REQUIRE(c.fused == 0);
  REQUIRE(c.not_finite == 6);
  REQUIRE(c.from_future == 1);
  REQUIRE(c.too_old == 2);
  // The oldest kept checkpoint still works.
  REQUIRE(kf.UpdatePosition(kf.history_start(), kf.e(), R) == FusionResult::kFused);

  // Predict: bad steps are skipped and counted; a NaN input holds the last finite one.
  const double t = kf.time();
  REQUIRE_FALSE(kf.Predict(kNaN, Vector2<double>::Zero(), kH));
  REQUIRE_FALSE(kf.Predict(t, Vector2<double>::Zero(), -1.0));
  REQUIRE_FALSE(kf.Predict(t, Vector2<double>::Zero(), 2.0 * kMaxPredictStep));
  REQUIRE(kf.time() == t);
  const Vector2<double> e_before = kf.e();
  REQUIRE(kf.Predict(t, Vector2<double>(kNaN, 0.0), 1.0));
  REQUIRE(std::abs(kf.e()(0) - (e_before(0) + 1.0 * (0.1 + kf.c()(0)))) < 1e-12);
  REQUIRE(kf.counters().predict_skipped == 4);

  PathParameterKf path{PathParameterKfConfig{}};
  path.Reset(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Matrix3d::Identity());
  path.Predict(1.0);
  REQUIRE(path.UpdateBroadcast(-1.0, Eigen::Vector3d::Zero()) == FusionResult::kFromFuture);
  REQUIRE(path.UpdateBroadcast(5.0, Eigen::Vector3d::Zero()) == FusionResult::kTooOld);
  REQUIRE(path.UpdateBroadcast(kNaN, Eigen::Vector3d::Zero()) == FusionResult::kNotFinite);
  REQUIRE(path.UpdateBroadcast(0.5, Eigen::Vector3d(kNaN, 0, 0)) == FusionResult::kNotFinite);
  REQUIRE_FALSE(path.Predict(kNaN));
  LeaderEkf ekf{LeaderEkfConfig{}};
  REQUIRE(ekf.UpdateGps(Vector2<double>(kNaN, 0.0)) == FusionResult::kNotFinite);
  REQUIRE_FALSE(ekf.Predict(-kH));
  REQUIRE(ekf.state().allFinite());
}

TEST_CASE(
    "Kalman: over long random runs with garbage inputs the state stays finite and P "
    "symmetric PSD",
    "[core][estimation][kalman]") {
  rc::prop("RelativeKf", [] {
    RelativeKfConfig config;
    config.sign = *rc::gen::element(1, -1);
    config.q_e = *rc::gen::element(0.0, 1e-6, 0.01, 1.0);
    config.q_c = *rc::gen::element(0.0, 1e-8, 1e-5, 0.1);
    config.gate.enabled = *rc::gen::arbitrary<bool>();
    auto kf = std::make_unique<RelativeKf>(config);
    kf->Reset(0.0, Vector4d::Zero(), Matrix4d::Identity() * *rc::gen::element(0.0, 1e-6, 1.0, 1e4));
    const int ops = *rc::gen::inRange(50, 600);
    auto garbage = [] {
      return *rc::gen::element(kNaN, kInf, -kInf, 1e300, -1e300, 0.0, *GenReal(-50.0, 50.0),
                               *GenReal(-50.0, 50.0), *GenReal(-1.0, 1.0));
    };
    for (int i = 0; i < ops; ++i) {
      const int op = *rc::gen::inRange(0, 10);
      const bool bad = *rc::gen::inRange(0, 8) == 0;
      if (op < 5) {
        const double dt = bad ? garbage() : *rc::gen::element(kH, kH, 0.01, 1.0);
        kf->Predict(kf->time(), Vector2<double>(bad ? garbage() : *GenReal(-1, 1), *GenReal(-1, 1)),
                    dt);
      } else if (op < 9) {
        const double t = bad ? garbage() : kf->time() - *GenReal(-1.0, 60.0);
        const Vector2<double> y(bad ? garbage() : *GenReal(-30, 30), *GenReal(-30, 30));
        const Matrix2<double> R =
            bad ? Matrix2<double>::Identity() * garbage() : GenNoise<2>(1e-3, 3.0);
        kf->UpdatePosition(t, y, R);
      } else {
        const Vector2<double> y(bad ? garbage() : *GenReal(-1, 1), *GenReal(-1, 1));
        kf->UpdateVelocity(y, GenNoise<2>(1e-3, 0.5));
      }
      RC_ASSERT(kf->state().allFinite());
      RC_ASSERT(SymmetricPsd<4>(kf->covariance()));
    }
  });
  rc::prop("PathParameterKf", [] {
    PathParameterKfConfig config;
    config.gate.enabled = *rc::gen::arbitrary<bool>();
    auto kf = std::make_unique<PathParameterKf>(config);
    kf->Reset(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Matrix3d::Identity());
    const int ops = *rc::gen::inRange(50, 600);
    for (int i = 0; i < ops; ++i) {
      if (*rc::gen::inRange(0, 3) > 0) {
        kf->Predict(*rc::gen::element(kH, kH, kNaN, -1.0, 5.0));
      } else {
        const double age = *rc::gen::element(0.0, 1.0, 3.0, -1.0, kNaN, 100.0, *GenReal(0, 40));
        const Eigen::Vector3d z(*GenReal(0, 2),
                                *rc::gen::element(kNaN, 10.0, -3.0, *GenReal(-4, 4)),
                                *GenReal(-0.1, 0.1));
        kf->UpdateBroadcast(age, z, GenNoise<3>(1e-3, 0.3));
      }
      RC_ASSERT(kf->state().allFinite());
      RC_ASSERT(kf->chi() >= -math::kPi);
      RC_ASSERT(kf->chi() < math::kPi);
      RC_ASSERT(SymmetricPsd<3>(kf->covariance()));
    }
  });
  rc::prop("LeaderEkf", [] {
    LeaderEkfConfig config;
    config.gate.enabled = *rc::gen::arbitrary<bool>();
    LeaderEkf ekf(config);
    Vector5d x0;
    x0 << 1.0, 0.5, 0.01, 0.0, 0.0;
    ekf.Reset(x0, Matrix5d::Identity());
    const int ops = *rc::gen::inRange(50, 600);
    for (int i = 0; i < ops; ++i) {
      if (*rc::gen::inRange(0, 3) > 0) {
        ekf.Predict(*rc::gen::element(kH, kH, kNaN, -1.0, 5.0));
      } else {
        ekf.UpdateGps(Vector2<double>(*rc::gen::element(kNaN, 1e300, *GenReal(-100, 100)),
                                      *GenReal(-100, 100)));
      }
      RC_ASSERT(ekf.state().allFinite());
      RC_ASSERT(SymmetricPsd<5>(ekf.covariance()));
    }
  });
}

// ------------------------------------------------------------------------------------------
// The hot path allocates nothing.

TEST_CASE("Kalman: every step of every filter allocates nothing",
          "[core][estimation][kalman][alloc]") {
  if (!testing::AllocationCountingAvailable()) {
    WARN("allocation counting is unavailable in this build (sanitizer); skipped");
    return;
  }
  auto relative = std::make_unique<RelativeKf>(RelativeKfConfig{});
  auto path = std::make_unique<PathParameterKf>(PathParameterKfConfig{});
  auto ekf = std::make_unique<LeaderEkf>(LeaderEkfConfig{});
  relative->Reset(0.0, Vector4d::Zero(), Matrix4d::Identity());
  path->Reset(Eigen::Vector3d(0.3, 0.0, 0.0), Eigen::Matrix3d::Identity());
  Vector5d x0;
  x0 << 1.0, 0.0, 0.0, 0.0, 0.0;
  ekf->Reset(x0, Matrix5d::Identity());
  const Matrix2<double> R = Matrix2<double>::Identity() * 0.04;
  double checksum = 0.0;
  long results = 0;

  testing::AllocationCounter counter;
  for (int k = 0; k < 2000; ++k) {  // 400 s: the histories wrap around
    const double t = kH * k;
    relative->Predict(t, Vector2<double>(0.1, 0.0), kH);
    path->Predict(kH);
    ekf->Predict(kH);
    if (k % 5 == 0) {
      results += static_cast<long>(relative->UpdateVelocity(Vector2<double>(0.0, 0.1), R * 0.01));
      results += static_cast<long>(ekf->UpdateGps(Vector2<double>(0.1 * k, 0.0)));
    }
    if (k % 25 == 0) {
      // Delayed (5 s, 25 steps to replay), fresh, outlier, too old, future, NaN.
      results +=
          static_cast<long>(relative->UpdatePosition(relative->time() - 5.0, relative->e(), R));
      results += static_cast<long>(relative->UpdatePosition(relative->time(), relative->e(), R));
      results += static_cast<long>(relative->UpdatePosition(
          relative->time() - 1.0, relative->e() + Vector2<double>(100, 0), R));
      results +=
          static_cast<long>(relative->UpdatePosition(relative->time() - 1000.0, relative->e(), R));
      results +=
          static_cast<long>(relative->UpdatePosition(relative->time() + 1.0, relative->e(), R));
      results += static_cast<long>(relative->UpdatePosition(kNaN, relative->e(), R));
      results += static_cast<long>(path->UpdateBroadcast(3.0, path->state()));
      results += static_cast<long>(path->UpdateBroadcast(0.0, path->state()));
      results += static_cast<long>(path->UpdateBroadcastAt(path->time() - 2.0, path->state(),
                                                           Eigen::Matrix3d::Identity() * 1e-4));
    }
    checksum += relative->state().sum() + path->state().sum() + ekf->state().sum() +
                relative->covariance().trace() + relative->last_nis();
  }
  const FilterCounters relative_counters = relative->counters();
  // Reset with valid arguments too (the vehicle loop re-initialises a filter on its hot path).
  relative->Reset(relative->time(), relative->state(), relative->covariance());
  path->Reset(path->state(), path->covariance(), path->time());
  ekf->Reset(ekf->state(), ekf->covariance());
  const long allocations = counter.count();
  REQUIRE(std::isfinite(checksum));
  REQUIRE(results > 0);
  REQUIRE(allocations == 0);
  REQUIRE(relative_counters.fused > 0);
  REQUIRE(relative_counters.rejected_outlier > 0);
  REQUIRE(relative_counters.too_old > 0);
  REQUIRE(relative_counters.from_future > 0);
  REQUIRE(relative_counters.not_finite > 0);
}

}  // namespace
}  // namespace shoal
