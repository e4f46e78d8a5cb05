#include "core/estimation/kalman.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "core/common/validate.h"

namespace shoal {

std::string_view ToString(FusionResult result) {
  switch (result) {
    case FusionResult::kFused:
      return "fused";
    case FusionResult::kRejectedOutlier:
      return "rejected_outlier";
    case FusionResult::kTooOld:
      return "too_old";
    case FusionResult::kFromFuture:
      return "from_future";
    case FusionResult::kNotFinite:
      return "not_finite";
    case FusionResult::kNotApplicable:
      return "not_applicable";
  }
  return "unknown";
}

void FilterCounters::Count(FusionResult result) {
  switch (result) {
    case FusionResult::kFused:
      ++fused;
      break;
    case FusionResult::kRejectedOutlier:
      ++rejected_outlier;
      break;
    case FusionResult::kTooOld:
      ++too_old;
      break;
    case FusionResult::kFromFuture:
      ++from_future;
      break;
    case FusionResult::kNotFinite:
      ++not_finite;
      break;
    case FusionResult::kNotApplicable:
      ++not_applicable;
      break;
  }
}

// ------------------------------------------------------------------------------------------
// Chi-square distribution.

namespace {

// Regularised incomplete gamma P(a, x) and its complement Q(a, x) = 1 - P(a, x), each computed
// where it is accurate (Numerical Recipes' gser/gcf split).
void IncompleteGamma(double a, double x, double* P, double* Q) {
  if (!(x > 0.0)) {
    *P = 0.0;
    *Q = 1.0;
    return;
  }
  if (std::isinf(x)) {
    *P = 1.0;
    *Q = 0.0;
    return;
  }
  const double log_prefix = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-17) break;
    }
    *P = std::min(1.0, sum * std::exp(log_prefix));
    *Q = 1.0 - *P;
  } else {
    // Modified Lentz evaluation of the continued fraction for Q.
    constexpr double kTiny = 1e-300;
    double b = x + 1.0 - a;
    double c = 1.0 / kTiny;
    double d = 1.0 / b;
    double h = d;
    for (int i = 1; i < 100000; ++i) {
      const double an = -i * (i - a);
      b += 2.0;
      d = an * d + b;
      if (std::abs(d) < kTiny) d = kTiny;
      c = b + an / c;
      if (std::abs(c) < kTiny) c = kTiny;
      d = 1.0 / d;
      const double delta = d * c;
      h *= delta;
      if (std::abs(delta - 1.0) < 1e-16) break;
    }
    *Q = std::min(1.0, std::exp(log_prefix) * h);
    *P = 1.0 - *Q;
  }
}

// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9); only
// the starting point of the chi-square Newton iteration.
double NormalQuantile(double p) {
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  if (p < kLow) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - kLow) {
    const double q = std::sqrt(-2.0 * std::log1p(-p));
    return -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  const double q = p - 0.5;
  const double r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

void RequireDof(int dof) {
  if (dof < 1) ThrowParameterError("chi_square.dof", std::to_string(dof), "must be >= 1");
}

}  // namespace

double ChiSquareCdf(double x, int dof) {
  RequireDof(dof);
  if (std::isnan(x)) ThrowParameterError("chi_square.x", FormatValue(x), "must not be NaN");
  double P = 0.0;
  double Q = 1.0;
  IncompleteGamma(0.5 * dof, 0.5 * x, &P, &Q);
  return P;
}

double ChiSquareQuantile(double p, int dof) {
  RequireDof(dof);
  if (!(p > 0.0 && p < 1.0)) {
    ThrowParameterError("chi_square.p", FormatValue(p), "must be in (0, 1)");
  }
  if (dof == 2) return -2.0 * std::log1p(-p);
  const double k = dof;
  const double a = 0.5 * k;
  // Wilson-Hilferty: (X/k)^(1/3) is nearly normal with mean 1 - 2/(9k), variance 2/(9k).
  const double h = 2.0 / (9.0 * k);
  const double cube = 1.0 - h + NormalQuantile(p) * std::sqrt(h);
  double x = k * cube * cube * cube;
  if (!(x > 0.0) || !std::isfinite(x)) {
    // Lower tail: P(a, x/2) ~ (x/2)^a / Gamma(a + 1).
    x = 2.0 * std::exp((std::log(p) + std::lgamma(a + 1.0)) / a);
  }
  const bool upper = p > 0.5;
  const double log_norm = -a * std::log(2.0) - std::lgamma(a);
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration < 200; ++iteration) {
    double P = 0.0;
    double Q = 1.0;
    IncompleteGamma(a, 0.5 * x, &P, &Q);
    // f(x) = CDF(x) - p, from the complement in the upper tail.
    const double f = upper ? (1.0 - p) - Q : P - p;
    if (f == 0.0) return x;
    if (f > 0.0) {
      hi = x;
    } else {
      lo = x;
    }
    const double pdf = std::exp((a - 1.0) * std::log(x) - 0.5 * x + log_norm);
    double next = x - f / pdf;
    if (!(next > lo && next < hi) || !std::isfinite(next)) {
      next = std::isinf(hi) ? 2.0 * x : 0.5 * (lo + hi);
    }
    if (std::abs(next - x) <= 1e-15 * x) return next;
    x = next;
  }
  return x;
}

// ------------------------------------------------------------------------------------------
// Shared pieces of the three filters.

namespace {

using kalman_detail::LoggedFix;

void RequireGate(const std::string& prefix, const GateConfig& gate) {
  if (!(gate.probability > 0.0 && gate.probability < 1.0)) {
    ThrowParameterError(prefix + ".gate.probability", FormatValue(gate.probability),
                        "must be in (0, 1)");
  }
}

template <int N>
void RequireFiniteVector(std::string_view field, const Eigen::Matrix<double, N, 1>& x) {
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(x(i))) {
      ThrowParameterError(std::string(field) + "[" + std::to_string(i) + "]", FormatValue(x(i)),
                          "must be finite");
    }
  }
}

// (string_view fields: a Reset with valid inputs allocates nothing, as the vehicle loop
// re-initialises the filter on its hot path, core/sim/trial_vehicle.h.)
// Finite, symmetric (to 1e-9 relative) and positive semidefinite (eigenvalues >= -1e-12 of the
// largest); returns the symmetrised matrix.
template <int N>
Eigen::Matrix<double, N, N> RequireCovariance(std::string_view field,
                                              const Eigen::Matrix<double, N, N>& P) {
  if (!P.allFinite()) ThrowParameterError(field, "(not finite)", "must be finite");
  const double scale = std::max(1.0, P.cwiseAbs().maxCoeff());
  const double asymmetry = (P - P.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-9 * scale) {
    ThrowParameterError(field, "asymmetry " + FormatValue(asymmetry), "must be symmetric");
  }
  Eigen::Matrix<double, N, N> S = 0.5 * (P + P.transpose());  // not const: returned by move
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(S, Eigen::EigenvaluesOnly);
  const double lambda_min = eig.eigenvalues()(0);
  if (lambda_min < -1e-12 * scale) {
    ThrowParameterError(field, "lambda_min " + FormatValue(lambda_min),
                        "must be positive semidefinite");
  }
  return S;
}

// A measurement covariance usable by a step: finite, and symmetric positive definite after
// symmetrising (Cholesky succeeds). Never throws.
template <int M>
bool UsableNoise(const Eigen::Matrix<double, M, M>& R, Eigen::Matrix<double, M, M>* R_sym) {
  if (!R.allFinite()) return false;
  const double scale = std::max(1e-300, R.cwiseAbs().maxCoeff());
  if ((R - R.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return false;
  *R_sym = 0.5 * (R + R.transpose());
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(*R_sym);
  return llt.info() == Eigen::Success && R_sym->diagonal().minCoeff() > 0.0;
}

// Kalman update with innovation nu, output matrix H and noise R, in Joseph form. Writes nis,
// then commits x and P only when the result is kFused (and finite).
template <int N, int M>
FusionResult KalmanUpdate(const Eigen::Matrix<double, M, 1>& nu,
                          const Eigen::Matrix<double, M, N>& H,
                          const Eigen::Matrix<double, M, M>& R, bool gate, double threshold,
                          Eigen::Matrix<double, N, 1>* x, Eigen::Matrix<double, N, N>* P,
                          double* nis) {
  if (!nu.allFinite()) return FusionResult::kNotFinite;
  const Eigen::Matrix<double, N, M> PHt = (*P) * H.transpose();
  Eigen::Matrix<double, M, M> S = H * PHt + R;
  S = (0.5 * (S + S.transpose())).eval();
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success) return FusionResult::kNotFinite;
  const Eigen::Matrix<double, M, 1> S_inv_nu = llt.solve(nu);
  const double d2 = nu.dot(S_inv_nu);
  if (!std::isfinite(d2)) return FusionResult::kNotFinite;
  *nis = d2;
  if (gate && d2 > threshold) return FusionResult::kRejectedOutlier;
  // K = P H^T S^-1, from K^T = S^-1 (P H^T)^T.
  const Eigen::Matrix<double, M, N> Kt = llt.solve(PHt.transpose());
  const Eigen::Matrix<double, N, M> K = Kt.transpose();
  const Eigen::Matrix<double, N, 1> x_new = *x + K * nu;
  const Eigen::Matrix<double, N, N> A = Eigen::Matrix<double, N, N>::Identity() - K * H;
  const Eigen::Matrix<double, N, N> P_joseph = A * (*P) * A.transpose() + K * R * K.transpose();
  const Eigen::Matrix<double, N, N> P_new = 0.5 * (P_joseph + P_joseph.transpose());
  if (!x_new.allFinite() || !P_new.allFinite()) return FusionResult::kNotFinite;
  *x = x_new;
  *P = P_new;
  return FusionResult::kFused;
}

// The path-parameter model (6.20)-(6.21) for the delayed-fusion engine.
struct PathModel {
  static constexpr int N = 3;
  using X = Eigen::Vector3d;
  using P = Eigen::Matrix3d;
  using U = Eigen::Matrix<double, 1, 1>;
  double q_V;
  double q_chi;
  double q_w;

  // Exact propagation over tau (s): F(tau) and Q(tau) of kalman.h.
  void Propagate(X* x, P* Pm, const U& /*u*/, double tau) const {
    if (!(tau > 0.0)) return;
    (*x)(1) = math::WrapToPi((*x)(1) + (*x)(2) * tau);
    Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
    F(1, 2) = tau;
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    Q(0, 0) = q_V * tau;
    Q(1, 1) = q_chi * tau + q_w * tau * tau * tau / 3.0;
    Q(1, 2) = Q(2, 1) = q_w * tau * tau / 2.0;
    Q(2, 2) = q_w * tau;
    const Eigen::Matrix3d next = F * (*Pm) * F.transpose() + Q;
    *Pm = 0.5 * (next + next.transpose());
  }

  // (6.21): y = x, with the chi innovation wrapped to [-pi, pi).
  FusionResult Apply(const LoggedFix<3>& fix, X* x, P* Pm, bool gate, double threshold,
                     double* nis) const {
    Eigen::Vector3d nu = fix.y - *x;
    nu(1) = math::WrapToPi(fix.y(1) - (*x)(1));
    const FusionResult r =
        KalmanUpdate<3, 3>(nu, Eigen::Matrix3d::Identity(), fix.R, gate, threshold, x, Pm, nis);
    if (r == FusionResult::kFused) (*x)(1) = math::WrapToPi((*x)(1));
    return r;
  }
};

// The relative-position/current model (6.22)-(6.26) for the delayed-fusion engine.
struct RelativeModel {
  static constexpr int N = 4;
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 1;
  using X = Vector4d;
  using P = Matrix4d;
  using U = Vector2<double>;
  double sign;
  double q_e;
  double q_c;

  // Exact propagation over tau (s) with z held: e += tau (z + s c); P = F P F^T + Q(tau).
  void Propagate(X* x, P* Pm, const U& z, double tau) const {
    if (!(tau > 0.0)) return;
    x->head<2>() += tau * (z + sign * x->tail<2>());
    Matrix4d F = Matrix4d::Identity();
    F(0, 2) = F(1, 3) = sign * tau;
    const double q_ee = q_e * tau + q_c * tau * tau * tau / 3.0;
    const double q_ec = sign * q_c * tau * tau / 2.0;
    const double q_cc = q_c * tau;
    Matrix4d Q = Matrix4d::Zero();
    Q(0, 0) = Q(1, 1) = q_ee;
    Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = q_ec;
    Q(2, 2) = Q(3, 3) = q_cc;
    const Matrix4d next = F * (*Pm) * F.transpose() + Q;
    *Pm = 0.5 * (next + next.transpose());
  }

  // (6.25)-(6.26): a position fix measures e (H = [I, 0]); the DVL's y' measures c (H = [0, I]).
  FusionResult Apply(const LoggedFix<2>& fix, X* x, P* Pm, bool gate, double threshold,
                     double* nis) const {
    Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
    const int offset = fix.kind == kPosition ? 0 : 2;
    H(0, offset) = H(1, offset + 1) = 1.0;
    const Vector2<double> nu = fix.y - x->segment<2>(offset);
    return KalmanUpdate<4, 2>(nu, H, fix.R, gate, threshold, x, Pm, nis);
  }
};

template <class Model, class History>
void PushCheckpoint(History* h, double t, double dt, const typename Model::U& u,
                    const typename Model::X& x, const typename Model::P& P) {
  auto& cp = h->checkpoints;
  if (cp.full()) cp.pop_front();
  cp.push_back({});
  auto& entry = cp.back();
  entry.t = t;
  entry.dt = dt;
  entry.u = u;
  entry.x = x;
  entry.P = P;
  // Fixes valid at or before the oldest checkpoint are part of its state.
  while (!h->log.empty() && h->log.front().t <= cp.front().t) h->log.pop_front();
}

template <class History, class Fix>
void AppendFix(History* h, const Fix& fix) {
  if (h->log.full()) {
    h->dropped_after = std::max(h->dropped_after, h->log.front().t);
    h->log.pop_front();
  }
  h->log.push_back(fix);
}

template <class History>
double HistoryStart(const History& h, double now) {
  const auto& cp = h.checkpoints;
  for (int i = 0; i < cp.size(); ++i) {
    if (cp[i].t >= h.dropped_after) return cp[i].t;
  }
  return now;
}

// Fuses `fix` at its time of validity fix.t (see kalman.h, "Delayed measurements"): fresh fixes
// directly; older ones by rollback to the newest checkpoint at or before fix.t, exact
// propagation to fix.t through the logged fixes in between, the update, and a replay of the
// rest of the history to now that rewrites the later checkpoints. Nothing changes unless the
// result is kFused.
template <class Model, class History, class Fix>
FusionResult FuseAtTime(const Model& model, History* h, double now, typename Model::X* x_now,
                        typename Model::P* P_now, Fix fix, bool gate, double threshold,
                        double* nis) {
  if (fix.t > now + kTimeTolerance) return FusionResult::kFromFuture;
  if (fix.t >= now - kTimeTolerance) {
    fix.t = now;
    const FusionResult r = model.Apply(fix, x_now, P_now, gate, threshold, nis);
    if (r == FusionResult::kFused) AppendFix(h, fix);
    return r;
  }
  auto& cps = h->checkpoints;
  auto& log = h->log;
  const int n = cps.size();
  int k = n - 1;
  while (k >= 0 && cps[k].t > fix.t + kTimeTolerance) --k;
  if (k < 0 || h->dropped_after > cps[k].t) return FusionResult::kTooOld;
  if (fix.t <= cps[k].t + kTimeTolerance) fix.t = cps[k].t;

  // The prior at fix.t: from checkpoint k through the logged fixes valid in (t_k, fix.t].
  int li = log.size();
  while (li > 0 && log[li - 1].t > cps[k].t) --li;
  typename Model::X x = cps[k].x;
  typename Model::P P = cps[k].P;
  double t = cps[k].t;
  double ignored = 0.0;
  while (li < log.size() && log[li].t <= fix.t) {
    model.Propagate(&x, &P, cps[k].u, log[li].t - t);
    t = log[li].t;
    model.Apply(log[li], &x, &P, false, 0.0, &ignored);
    ++li;
  }
  model.Propagate(&x, &P, cps[k].u, fix.t - t);
  t = fix.t;
  const FusionResult r = model.Apply(fix, &x, &P, gate, threshold, nis);
  if (r != FusionResult::kFused) return r;

  if (log.full()) {
    if (li == 0) return FusionResult::kTooOld;  // every logged fix is later: cannot keep all
    h->dropped_after = std::max(h->dropped_after, log.front().t);
    log.pop_front();
    --li;
  }
  log.insert(li, fix);
  ++li;
  if (fix.t == cps[k].t) {
    cps[k].x = x;
    cps[k].P = P;
  }
  // Replay to now with the stored inputs and the later logged fixes (not gated again).
  for (int j = k; j < n; ++j) {
    const double end = j + 1 < n ? cps[j + 1].t : now;
    while (li < log.size() && log[li].t <= end) {
      model.Propagate(&x, &P, cps[j].u, log[li].t - t);
      t = log[li].t;
      model.Apply(log[li], &x, &P, false, 0.0, &ignored);
      ++li;
    }
    model.Propagate(&x, &P, cps[j].u, end - t);
    t = end;
    if (j + 1 < n) {
      cps[j + 1].x = x;
      cps[j + 1].P = P;
    }
  }
  if (!x.allFinite() || !P.allFinite()) return FusionResult::kNotFinite;  // not reached
  *x_now = x;
  *P_now = P;
  return FusionResult::kFused;
}

bool UsableStep(double dt) { return std::isfinite(dt) && dt >= 0.0 && dt <= kMaxPredictStep; }

}  // namespace

// ------------------------------------------------------------------------------------------
// LeaderEkf (6.16)-(6.19).

void ValidateLeaderEkfConfig(const LeaderEkfConfig& config) {
  RequireNonNegative("filters.leader_ekf.q_V", config.q_V);
  RequireNonNegative("filters.leader_ekf.q_chi", config.q_chi);
  RequireNonNegative("filters.leader_ekf.q_w", config.q_w);
  RequireNonNegative("filters.leader_ekf.q_xy", config.q_xy);
  RequirePositive("filters.leader_ekf.gps_sigma", config.gps_sigma);
  RequireGate("filters.leader_ekf", config.gate);
}

LeaderEkf::LeaderEkf(const LeaderEkfConfig& config)
    : config_((ValidateLeaderEkfConfig(config), config)),
      gate_threshold_2_(ChiSquareQuantile(config.gate.probability, 2)) {}

void LeaderEkf::Reset(const Vector5d& x0, const Matrix5d& P0) {
  RequireFiniteVector<5>("filters.leader_ekf.x0", x0);
  P_ = RequireCovariance<5>("filters.leader_ekf.P0", P0);
  x_ = x0;
  x_(kChi) = math::WrapToPi(x_(kChi));
  counters_ = FilterCounters{};
  last_nis_ = 0.0;
}

bool LeaderEkf::Predict(double dt) {
  if (!UsableStep(dt)) {
    ++counters_.predict_skipped;
    return false;
  }
  const double V = x_(kV);
  const double c = std::cos(x_(kChi));
  const double s = std::sin(x_(kChi));
  // (6.19): x_{k+1} = x_k + f(x_k) dt with f of (6.16); F = I + df/dx dt at x_k.
  Vector5d x_next = x_;
  x_next(kChi) = math::WrapToPi(x_(kChi) + x_(kW) * dt);
  x_next(kX) += V * c * dt;
  x_next(kY) += V * s * dt;
  Matrix5d F = Matrix5d::Identity();
  F(kChi, kW) = dt;
  F(kX, kV) = c * dt;
  F(kX, kChi) = -V * s * dt;
  F(kY, kV) = s * dt;
  F(kY, kChi) = V * c * dt;
  Vector5d q;
  q << config_.q_V, config_.q_chi, config_.q_w, config_.q_xy, config_.q_xy;
  Matrix5d P_next = F * P_ * F.transpose();
  P_next.diagonal() += q * dt;
  P_next = (0.5 * (P_next + P_next.transpose())).eval();
  if (!x_next.allFinite() || !P_next.allFinite()) {
    ++counters_.predict_skipped;
    return false;
  }
  x_ = x_next;
  P_ = P_next;
  return true;
}

FusionResult LeaderEkf::UpdateGps(const Vector2<double>& xy) {
  const double var = config_.gps_sigma * config_.gps_sigma;
  return UpdateGps(xy, Matrix2<double>::Identity() * var);
}

FusionResult LeaderEkf::UpdateGps(const Vector2<double>& xy, const Matrix2<double>& R) {
  Matrix2<double> R_sym;
  FusionResult r = FusionResult::kNotFinite;
  if (xy.allFinite() && UsableNoise<2>(R, &R_sym)) {
    // (6.17): y = [x, y] = H x, H = [0 0 0 1 0; 0 0 0 0 1].
    Eigen::Matrix<double, 2, 5> H = Eigen::Matrix<double, 2, 5>::Zero();
    H(0, kX) = H(1, kY) = 1.0;
    const Vector2<double> nu = xy - x_.tail<2>();
    r = KalmanUpdate<5, 2>(nu, H, R_sym, config_.gate.enabled, gate_threshold_2_, &x_, &P_,
                           &last_nis_);
    if (r == FusionResult::kFused) x_(kChi) = math::WrapToPi(x_(kChi));
  }
  counters_.Count(r);
  return r;
}

// ------------------------------------------------------------------------------------------
// PathParameterKf (6.20)-(6.21).

void ValidatePathParameterKfConfig(const PathParameterKfConfig& config) {
  RequireNonNegative("filters.path.q_V", config.q_V);
  RequireNonNegative("filters.path.q_chi", config.q_chi);
  RequireNonNegative("filters.path.q_w", config.q_w);
  RequirePositive("filters.path.sigma_V", config.sigma_V);
  RequirePositive("filters.path.sigma_chi", config.sigma_chi);
  RequirePositive("filters.path.sigma_w", config.sigma_w);
  RequireGate("filters.path", config.gate);
}

PathParameterKf::PathParameterKf(const PathParameterKfConfig& config)
    : config_((ValidatePathParameterKfConfig(config), config)),
      R_default_(Eigen::Vector3d(config.sigma_V * config.sigma_V,
                                 config.sigma_chi * config.sigma_chi,
                                 config.sigma_w * config.sigma_w)
                     .asDiagonal()),
      gate_threshold_3_(ChiSquareQuantile(config.gate.probability, 3)) {}

void PathParameterKf::Reset(const Eigen::Vector3d& x0, const Eigen::Matrix3d& P0, double t0) {
  RequireFinite("filters.path.t0", t0);
  RequireFiniteVector<3>("filters.path.x0", x0);
  P_ = RequireCovariance<3>("filters.path.P0", P0);
  x_ = x0;
  x_(kChi) = math::WrapToPi(x_(kChi));
  time_ = t0;
  counters_ = FilterCounters{};
  last_nis_ = 0.0;
  history_.Clear();
}

bool PathParameterKf::Predict(double dt) {
  if (!UsableStep(dt)) {
    ++counters_.predict_skipped;
    return false;
  }
  if (dt == 0.0) return true;
  const PathModel model{config_.q_V, config_.q_chi, config_.q_w};
  const PathModel::U u = PathModel::U::Zero();
  PushCheckpoint<PathModel>(&history_, time_, dt, u, x_, P_);
  model.Propagate(&x_, &P_, u, dt);
  time_ += dt;
  return true;
}

FusionResult PathParameterKf::UpdateBroadcast(double age, const Eigen::Vector3d& z) {
  return UpdateBroadcastAt(time_ - age, z, R_default_);
}

FusionResult PathParameterKf::UpdateBroadcast(double age, const Eigen::Vector3d& z,
                                              const Eigen::Matrix3d& R) {
  return UpdateBroadcastAt(time_ - age, z, R);
}

FusionResult PathParameterKf::UpdateBroadcastAt(double t_valid, const Eigen::Vector3d& z) {
  return UpdateBroadcastAt(t_valid, z, R_default_);
}

FusionResult PathParameterKf::UpdateBroadcastAt(double t_valid, const Eigen::Vector3d& z,
                                                const Eigen::Matrix3d& R) {
  LoggedFix<3> fix;
  FusionResult r = FusionResult::kNotFinite;
  if (std::isfinite(t_valid) && z.allFinite() && UsableNoise<3>(R, &fix.R)) {
    fix.t = t_valid;
    fix.y = z;
    const PathModel model{config_.q_V, config_.q_chi, config_.q_w};
    r = FuseAtTime(model, &history_, time_, &x_, &P_, fix, config_.gate.enabled, gate_threshold_3_,
                   &last_nis_);
  }
  counters_.Count(r);
  return r;
}

double PathParameterKf::history_start() const { return HistoryStart(history_, time_); }

// ------------------------------------------------------------------------------------------
// RelativeKf (6.22)-(6.26).

void ValidateRelativeKfConfig(const RelativeKfConfig& config) {
  if (config.sign != 1 && config.sign != -1) {
    ThrowParameterError("filters.relative.sign", std::to_string(config.sign),
                        "must be +1 (upper segment) or -1 (lower segment)");
  }
  RequireNonNegative("filters.relative.q_e", config.q_e);
  RequireNonNegative("filters.relative.q_c", config.q_c);
  RequireGate("filters.relative", config.gate);
}

RelativeKf::RelativeKf(const RelativeKfConfig& config)
    : config_((ValidateRelativeKfConfig(config), config)),
      gate_threshold_2_(ChiSquareQuantile(config.gate.probability, 2)) {}

void RelativeKf::Reset(double t0, const Vector4d& x0, const Matrix4d& P0) {
  RequireFinite("filters.relative.t0", t0);
  RequireFiniteVector<4>("filters.relative.x0", x0);
  P_ = RequireCovariance<4>("filters.relative.P0", P0);
  x_ = x0;
  time_ = t0;
  z_held_.setZero();
  counters_ = FilterCounters{};
  last_nis_ = 0.0;
  history_.Clear();
}

bool RelativeKf::Predict(double t, const Vector2<double>& z, double dt) {
  const double end = t + dt;
  if (!std::isfinite(t) || !std::isfinite(dt) || !std::isfinite(end) || !UsableStep(end - time_)) {
    ++counters_.predict_skipped;
    return false;
  }
  if (z.allFinite()) {
    z_held_ = z;
  } else {
    ++counters_.predict_skipped;  // degraded: the last finite input is held
  }
  const double tau = end - time_;
  if (tau == 0.0) return true;
  const RelativeModel model{static_cast<double>(config_.sign), config_.q_e, config_.q_c};
  Vector4d x = x_;
  Matrix4d P = P_;
  model.Propagate(&x, &P, z_held_, tau);
  if (!x.allFinite() || !P.allFinite()) {
    ++counters_.predict_skipped;
    return false;
  }
  PushCheckpoint<RelativeModel>(&history_, time_, tau, z_held_, x_, P_);
  x_ = x;
  P_ = P;
  time_ = end;
  return true;
}

FusionResult RelativeKf::UpdatePosition(double t_valid, const Vector2<double>& y,
                                        const Matrix2<double>& R) {
  LoggedFix<2> fix;
  FusionResult r = FusionResult::kNotFinite;
  if (std::isfinite(t_valid) && y.allFinite() && UsableNoise<2>(R, &fix.R)) {
    fix.t = t_valid;
    fix.kind = RelativeModel::kPosition;
    fix.y = y;
    const RelativeModel model{static_cast<double>(config_.sign), config_.q_e, config_.q_c};
    r = FuseAtTime(model, &history_, time_, &x_, &P_, fix, config_.gate.enabled, gate_threshold_2_,
                   &last_nis_);
  }
  counters_.Count(r);
  return r;
}

FusionResult RelativeKf::UpdateVelocity(const Vector2<double>& y, const Matrix2<double>& R,
                                        bool gated) {
  LoggedFix<2> fix;
  FusionResult r = FusionResult::kNotFinite;
  if (config_.sign != 1) {
    r = FusionResult::kNotApplicable;
  } else if (y.allFinite() && UsableNoise<2>(R, &fix.R)) {
    fix.t = time_;
    fix.kind = RelativeModel::kVelocity;
    fix.y = y;
    const RelativeModel model{1.0, config_.q_e, config_.q_c};
    r = FuseAtTime(model, &history_, time_, &x_, &P_, fix, gated && config_.gate.enabled,
                   gate_threshold_2_, &last_nis_);
  }
  counters_.Count(r);
  return r;
}

double RelativeKf::history_start() const { return HistoryStart(history_, time_); }

}  // namespace shoal
