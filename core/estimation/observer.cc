#include "core/estimation/observer.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/common/validate.h"

namespace shoal {

namespace {

// Relative tolerance for recognising conjugate pairs and real poles.
constexpr double kConjugateTolerance = 1e-12;

std::string FormatComplex(const std::complex<double>& p) {
  // Appended piecewise (GCC 12 warns falsely, -Wrestrict, on "(" + std::string).
  std::string out = "(";
  out += FormatValue(p.real());
  out += ", ";
  out += FormatValue(p.imag());
  out += ")";
  return out;
}

std::string FormatMatrix4(const Eigen::Matrix4d& M) {
  std::string out = "[";
  for (int i = 0; i < 4; ++i) {
    out += i == 0 ? "[" : ", [";
    for (int j = 0; j < 4; ++j) {
      if (j > 0) out += ", ";
      out += FormatValue(M(i, j));
    }
    out += "]";
  }
  return out + "]";
}

std::string PoleField(int i) { return "observer.poles[" + std::to_string(i) + "]"; }

double PoleScale(const std::complex<double>& p) { return std::max(1.0, std::abs(p)); }

bool IsReal(const std::complex<double>& p) {
  return 2.0 * std::abs(p.imag()) <= kConjugateTolerance * PoleScale(p);
}

double AxisSign(ObserverKind kind) { return kind == ObserverKind::kUpperCurrent ? 1.0 : -1.0; }

// Ackermann's formula for one axis, A_axis = [[0, s], [0, 0]], C_axis = [1, 0], char poly
// s^2 + a1 s + a0: k = phi(A_axis) O^-1 [0, 1]^T, O = [C; C A_axis].
Eigen::Vector2d AckermannAxis(double sign, double a1, double a0) {
  Eigen::Matrix2d A_axis;
  A_axis << 0.0, sign, 0.0, 0.0;
  Eigen::Matrix2d O;
  O << 1.0, 0.0, 0.0, sign;  // rows C and C A_axis
  const Eigen::Matrix2d phi = A_axis * A_axis + a1 * A_axis + a0 * Eigen::Matrix2d::Identity();
  return phi * O.inverse() * Eigen::Vector2d(0.0, 1.0);
}

double EigenvalueMatchError(const std::array<std::complex<double>, 4>& requested,
                            const Eigen::Vector4cd& eigenvalues,
                            std::array<std::complex<double>, 4>* matched) {
  std::array<int, 4> perm{0, 1, 2, 3};
  double best = std::numeric_limits<double>::infinity();
  do {
    double worst = 0.0;
    for (int i = 0; i < 4; ++i)
      worst = std::max(worst, std::abs(eigenvalues(perm[i]) - requested[i]));
    if (worst < best) {
      best = worst;
      for (int i = 0; i < 4; ++i) (*matched)[i] = eigenvalues(perm[i]);
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

}  // namespace

ObserverMatrices MakeObserverMatrices(ObserverKind kind) {
  ObserverMatrices m;
  m.A.setZero();
  m.A.topRightCorner<2, 2>() = AxisSign(kind) * Eigen::Matrix2d::Identity();
  m.B.setZero();
  m.B.topRows<2>().setIdentity();
  m.C.setZero();
  m.C.leftCols<2>().setIdentity();
  return m;
}

ObserverDesign PlaceObserverPoles(ObserverKind kind,
                                  const std::array<std::complex<double>, 4>& poles) {
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(poles[i].real()) || !std::isfinite(poles[i].imag())) {
      ThrowParameterError(PoleField(i), FormatComplex(poles[i]), "must be finite");
    }
  }
  for (int i = 0; i < 4; ++i) {
    if (!(poles[i].real() < 0.0)) {
      ThrowParameterError(PoleField(i), FormatComplex(poles[i]),
                          "unstable request: every eigenvalue of L = A - Ko C must have Re < 0");
    }
  }
  // Group into two axes: conjugate pairs first (in order of their first index), reals paired
  // in the order given.
  std::array<bool, 4> used{false, false, false, false};
  std::array<std::array<int, 2>, 2> groups{};
  int group_count = 0;
  std::array<int, 4> reals{};
  int real_count = 0;
  for (int i = 0; i < 4; ++i) {
    if (used[i]) continue;
    if (IsReal(poles[i])) {
      reals[real_count++] = i;
      used[i] = true;
      continue;
    }
    int partner = -1;
    for (int j = i + 1; j < 4 && partner < 0; ++j) {
      if (!used[j] && !IsReal(poles[j]) &&
          std::abs(poles[j] - std::conj(poles[i])) <= kConjugateTolerance * PoleScale(poles[i])) {
        partner = j;
      }
    }
    if (partner < 0) {
      ThrowParameterError(PoleField(i), FormatComplex(poles[i]),
                          "unplaceable: complex poles must come in conjugate pairs (each axis "
                          "of (A, C) is a real 2-state system)");
    }
    used[i] = used[partner] = true;
    groups[group_count++] = {i, partner};
  }
  // 4 - 2 * (complex pairs) reals remain: an even number.
  for (int r = 0; r + 1 < real_count; r += 2) groups[group_count++] = {reals[r], reals[r + 1]};
  // Groups are in order of discovery for pairs, then reals; order by first index.
  if (group_count == 2 &&
      std::min(groups[1][0], groups[1][1]) < std::min(groups[0][0], groups[0][1])) {
    std::swap(groups[0], groups[1]);
  }

  ObserverDesign design;
  design.kind = kind;
  design.requested = poles;
  design.Ko.setZero();
  const double sign = AxisSign(kind);
  for (int axis = 0; axis < 2; ++axis) {
    const std::complex<double> p = poles[groups[axis][0]];
    const std::complex<double> q = poles[groups[axis][1]];
    // (s - p)(s - q) = s^2 + a1 s + a0; real for a conjugate pair or two reals.
    const double a1 = -(p + q).real();
    const double a0 = (p * q).real();
    const Eigen::Vector2d k = AckermannAxis(sign, a1, a0);
    design.Ko(axis, axis) = k(0);
    design.Ko(axis + 2, axis) = k(1);
  }
  const ObserverMatrices m = MakeObserverMatrices(kind);
  design.L = m.A - design.Ko * m.C;
  const Eigen::EigenSolver<Eigen::Matrix4d> solver(design.L, /*computeEigenvectors=*/false);
  design.placement_error = EigenvalueMatchError(poles, solver.eigenvalues(), &design.achieved);
  return design;
}

std::array<std::complex<double>, 4> MakeDampedPoles(double damping, double w1, double w2) {
  RequirePositive("observer.damping", damping);
  RequirePositive("observer.w1", w1);
  RequirePositive("observer.w2", w2);
  std::array<std::complex<double>, 4> poles;
  const double ws[2] = {w1, w2};
  for (int k = 0; k < 2; ++k) {
    const double w = ws[k];
    if (damping < 1.0) {
      const double im = w * std::sqrt(1.0 - damping * damping);
      poles[2 * k] = {-damping * w, im};
      poles[2 * k + 1] = {-damping * w, -im};
    } else {
      const double root = std::sqrt(damping * damping - 1.0);
      poles[2 * k] = {-w * (damping - root), 0.0};
      poles[2 * k + 1] = {-w * (damping + root), 0.0};
    }
  }
  return poles;
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OBSERVER_TEMPLATES)

DiscreteObserver::DiscreteObserver(ObserverKind kind, const ObserverGain& Ko, double step)
    : kind_(kind), Ko_(Ko), step_(step) {
  if (!Ko.allFinite()) {
    std::string value = "[";
    for (int i = 0; i < 4; ++i) {
      value += i == 0 ? "[" : ", [";
      value += FormatValue(Ko(i, 0)) + ", " + FormatValue(Ko(i, 1)) + "]";
    }
    ThrowParameterError("observer.Ko", value + "]", "must be finite");
  }
  RequirePositive("observer.step", step);
  const ObserverMatrices m = MakeObserverMatrices(kind);
  // exp([[L, G], [0, 0]] h) = [[exp(L h), Int_0^h exp(L s) ds G], [0, I]], G = [B Ko].
  Eigen::Matrix<double, 8, 8> augmented = Eigen::Matrix<double, 8, 8>::Zero();
  augmented.topLeftCorner<4, 4>() = m.A - Ko * m.C;
  augmented.block<4, 2>(0, 4) = m.B;
  augmented.block<4, 2>(0, 6) = Ko;
  const Eigen::Matrix<double, 8, 8> scaled = augmented * step;
  const Eigen::Matrix<double, 8, 8> exponential = scaled.exp();
  Phi_ = exponential.topLeftCorner<4, 4>();
  Gz_ = exponential.block<4, 2>(0, 4);
  Gy_ = exponential.block<4, 2>(0, 6);
}

DiscreteObserver::DiscreteObserver(const ObserverDesign& design, double step)
    : DiscreteObserver(design.kind, design.Ko, step) {}

void DiscreteObserver::Reset(const Eigen::Matrix<double, 4, 1>& x_hat0) {
  if (!x_hat0.allFinite()) {
    ThrowParameterError("observer.initial_state",
                        "[" + FormatValue(x_hat0(0)) + ", " + FormatValue(x_hat0(1)) + ", " +
                            FormatValue(x_hat0(2)) + ", " + FormatValue(x_hat0(3)) + "]",
                        "must be finite");
  }
  x_hat_ = x_hat0;
  z_held_.setZero();
  skipped_updates_ = 0;
}

void DiscreteObserver::Step(const Vector2<double>& z, const Vector2<double>& y) {
  const bool z_finite = z.allFinite();
  const bool y_finite = y.allFinite();
  if (z_finite) z_held_ = z;
  Vector2<double> y_used = y;
  if (!z_finite || !y_finite) {
    // Skip the correction: zero innovation, y = C x_hat.
    y_used = x_hat_.head<2>();
    ++skipped_updates_;
  }
  const Eigen::Matrix<double, 4, 1> next = Phi_ * x_hat_ + Gz_ * z_held_ + Gy_ * y_used;
  x_hat_ = next;
}

ObserverBound CalcObserverBound(const Eigen::Matrix4d& L, const Eigen::Matrix4d& Q, double theta,
                                double b_norm) {
  if (!L.allFinite()) ThrowParameterError("observer_bound.L", FormatMatrix4(L), "must be finite");
  const Eigen::EigenSolver<Eigen::Matrix4d> eig_L(L, /*computeEigenvectors=*/false);
  const double max_real = eig_L.eigenvalues().real().maxCoeff();
  if (!(max_real < 0.0)) {
    ThrowParameterError("observer_bound.L", FormatMatrix4(L),
                        "must be Hurwitz (every eigenvalue with Re < 0; max Re = " +
                            FormatValue(max_real) + "), else (5.24) has no P > 0");
  }
  if (!Q.allFinite()) ThrowParameterError("observer_bound.Q", FormatMatrix4(Q), "must be finite");
  const double q_scale = Q.cwiseAbs().maxCoeff();
  if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-12 * q_scale) {
    ThrowParameterError("observer_bound.Q", FormatMatrix4(Q), "must be symmetric (Q = Q^T)");
  }
  const Eigen::Matrix4d Q_sym = 0.5 * (Q + Q.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig_Q(Q_sym, Eigen::EigenvaluesOnly);
  const double lambda_min_Q = eig_Q.eigenvalues()(0);
  if (!(lambda_min_Q > 0.0)) {
    ThrowParameterError(
        "observer_bound.Q", FormatMatrix4(Q),
        "must be positive definite (lambda_min = " + FormatValue(lambda_min_Q) + ")");
  }
  if (!std::isfinite(theta) || !(theta > 0.0) || !(theta < 1.0)) {
    ThrowParameterError("observer_bound.theta", FormatValue(theta),
                        "must be in (0, 1) (the split of x^T Q x in (5.25))");
  }
  RequireNonNegative("observer_bound.b_norm", b_norm);

  // Column k + 4 l of the operator is vec(L^T E_kl + E_kl L) (column-major vec).
  Eigen::Matrix<double, 16, 16> op;
  for (int l = 0; l < 4; ++l) {
    for (int k = 0; k < 4; ++k) {
      Eigen::Matrix4d E = Eigen::Matrix4d::Zero();
      E(k, l) = 1.0;
      const Eigen::Matrix4d image = L.transpose() * E + E * L;
      op.col(k + 4 * l) = Eigen::Map<const Eigen::Matrix<double, 16, 1>>(image.data());
    }
  }
  const Eigen::Matrix<double, 16, 1> rhs =
      -Eigen::Map<const Eigen::Matrix<double, 16, 1>>(Q_sym.data());
  const Eigen::Matrix<double, 16, 1> vec_P = op.fullPivLu().solve(rhs);
  const Eigen::Matrix4d P_raw = Eigen::Map<const Eigen::Matrix4d>(vec_P.data());

  ObserverBound out;
  out.P = 0.5 * (P_raw + P_raw.transpose());
  out.lyapunov_residual = (L.transpose() * out.P + out.P * L + Q_sym).cwiseAbs().maxCoeff();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig_P(out.P, Eigen::EigenvaluesOnly);
  out.lambda_min_P = eig_P.eigenvalues()(0);
  out.lambda_max_P = eig_P.eigenvalues()(3);
  if (!(out.lambda_min_P > 0.0)) {
    ThrowParameterError("observer_bound.L", FormatMatrix4(L),
                        "is too ill-conditioned: the computed P of (5.24) is not positive "
                        "definite (lambda_min = " +
                            FormatValue(out.lambda_min_P) + ")");
  }
  out.lambda_min_Q = lambda_min_Q;
  out.theta = theta;
  out.b_norm = b_norm;
  out.decrease_radius = 2.0 * out.lambda_max_P * b_norm / (theta * lambda_min_Q);
  out.invariant_level = out.lambda_max_P * out.decrease_radius * out.decrease_radius;
  out.ultimate_radius = out.decrease_radius * std::sqrt(out.lambda_max_P / out.lambda_min_P);
  return out;
}

}  // namespace shoal
