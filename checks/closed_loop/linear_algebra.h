#pragma once
/// @file
/// The planners' small linear algebra in double (checks/closed_loop/plan.cc,
/// checks/sampled/heading_plan.cc): central-difference Jacobians and Lyapunov equations.
/// Nothing here is a proof: the certificates check what the planners choose.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/LU>

namespace shoal::checks {

namespace internal {

// The symmetric P with L vec(P) = -vec(Q) (column-major), symmetrised.
template <int N>
Eigen::Matrix<double, N, N> SolveVectorised(const Eigen::Matrix<double, N * N, N * N>& L,
                                            const Eigen::Matrix<double, N, N>& Q) {
  constexpr int kN2 = N * N;
  Eigen::Matrix<double, kN2, 1> rhs;
  for (int i = 0; i < kN2; ++i) rhs(i) = -Q(i % N, i / N);
  const Eigen::Matrix<double, kN2, 1> x = L.fullPivLu().solve(rhs);
  Eigen::Matrix<double, N, N> P;
  for (int i = 0; i < kN2; ++i) P(i % N, i / N) = x(i);
  return 0.5 * (P + P.transpose());
}

}  // namespace internal

/// df/dx at x by central differences, the step 1e-6 (1 + |x_j|).
template <int N, typename F>
Eigen::Matrix<double, N, N> CentralDifferenceJacobian(const F& f,
                                                      const Eigen::Matrix<double, N, 1>& x) {
  Eigen::Matrix<double, N, N> J;
  for (int j = 0; j < N; ++j) {
    const double h = 1e-6 * (1.0 + std::abs(x(j)));
    Eigen::Matrix<double, N, 1> a = x;
    Eigen::Matrix<double, N, 1> b = x;
    a(j) += h;
    b(j) -= h;
    J.col(j) = (f(a) - f(b)) / (2.0 * h);
  }
  return J;
}

/// P with A^T P + P A = -Q (continuous time), symmetrised, by a Kronecker solve.
template <int N>
Eigen::Matrix<double, N, N> SolveLyapunov(const Eigen::Matrix<double, N, N>& A,
                                          const Eigen::Matrix<double, N, N>& Q) {
  constexpr int kN2 = N * N;
  Eigen::Matrix<double, kN2, kN2> L = Eigen::Matrix<double, kN2, kN2>::Zero();
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      for (int k = 0; k < N; ++k) {
        L(i + N * j, k + N * j) += A(k, i);  // (A^T P)_ij
        L(i + N * j, i + N * k) += A(k, j);  // (P A)_ij
      }
    }
  }
  return internal::SolveVectorised<N>(L, Q);
}

/// P with A^T P A - P = -Q (discrete time), symmetrised, by a Kronecker solve.
template <int N>
Eigen::Matrix<double, N, N> SolveDiscreteLyapunov(const Eigen::Matrix<double, N, N>& A,
                                                  const Eigen::Matrix<double, N, N>& Q) {
  constexpr int kN2 = N * N;
  Eigen::Matrix<double, kN2, kN2> L = -Eigen::Matrix<double, kN2, kN2>::Identity();
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      for (int k = 0; k < N; ++k) {
        for (int l = 0; l < N; ++l) L(i + N * j, k + N * l) += A(k, i) * A(l, j);  // (A^T P A)_ij
      }
    }
  }
  return internal::SolveVectorised<N>(L, Q);
}

}  // namespace shoal::checks
