#pragma once
/// @file
/// Proved bounds on small interval matrices, for the certificates' entry and contraction
/// obligations: the exact inverse of an upper-triangular factor, enclosed, and an upper bound of
/// a spectral norm by an interval Cholesky.

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>

#include <Eigen/Core>
#include <Eigen/SVD>

#include "proofs/interval/interval.h"

namespace shoal::proofs {

template <std::size_t N>
using IntervalMatrix = std::array<std::array<Interval, N>, N>;

/// |x|_2 of an interval vector, enclosed.
template <std::size_t N>
Interval Norm(const std::array<Interval, N>& x) {
  Interval s(0.0);
  for (const Interval& xi : x) s += sqr(xi);
  return sqrt(s);
}

/// An enclosure of U^-1 for U upper triangular with a nonzero diagonal (the entries below the
/// diagonal are ignored): back substitution in interval arithmetic.
template <std::size_t N>
IntervalMatrix<N> InverseUpperTriangular(
    const Eigen::Matrix<double, static_cast<int>(N), static_cast<int>(N)>& U) {
  constexpr int n = static_cast<int>(N);
  IntervalMatrix<N> inv{};
  for (int col = 0; col < n; ++col) {
    for (int i = n - 1; i >= 0; --i) {
      Interval s(i == col ? 1.0 : 0.0);
      for (int j = i + 1; j < n; ++j)
        s -= Interval(U(i, j)) * inv[static_cast<std::size_t>(j)][static_cast<std::size_t>(col)];
      inv[static_cast<std::size_t>(i)][static_cast<std::size_t>(col)] = s / Interval(U(i, i));
    }
  }
  return inv;
}

namespace internal {

// Is s^2 I - G positive definite for every G in the symmetric interval matrix mtm? An interval
// Cholesky: success proves it.
template <std::size_t N>
bool DominatesGram(const IntervalMatrix<N>& mtm, double s) {
  IntervalMatrix<N> L{};
  for (std::size_t j = 0; j < N; ++j) {
    Interval d = sqr(Interval(s)) - mtm[j][j];
    for (std::size_t k = 0; k < j; ++k) d -= sqr(L[j][k]);
    if (!(d.lo() > 0.0)) return false;
    L[j][j] = sqrt(d);
    for (std::size_t i = j + 1; i < N; ++i) {
      Interval t = -mtm[i][j];
      for (std::size_t k = 0; k < j; ++k) t -= L[i][k] * L[j][k];
      L[i][j] = t / L[j][j];
    }
  }
  return true;
}

// M^T M enclosed over every matrix in M, and the double norm of M's midpoints; false if M is
// not finite.
template <std::size_t N>
bool GramAndEstimate(const IntervalMatrix<N>& M, IntervalMatrix<N>* mtm, double* estimate) {
  constexpr int n = static_cast<int>(N);
  using Mat = Eigen::Matrix<double, n, n>;
  Mat mid;
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < N; ++j) {
      if (!M[i][j].IsFinite()) return false;
      mid(static_cast<int>(i), static_cast<int>(j)) = M[i][j].mid();
    }
  }
  *estimate = Eigen::JacobiSVD<Mat>(mid).singularValues()(0);
  for (std::size_t i = 0; i < N; ++i) {
    for (std::size_t j = 0; j < N; ++j) {
      Interval s(0.0);
      for (std::size_t k = 0; k < N; ++k) s += M[k][i] * M[k][j];
      (*mtm)[i][j] = s;
    }
  }
  return true;
}

}  // namespace internal

/// A proved upper bound of max |M|_2 over the matrices in M: s with s^2 I - M^T M positive
/// definite by interval Cholesky (M^T M enclosed over every matrix in M), s from the double norm
/// of the midpoints times each of `factors` in turn; INFINITY when all fail or M is not finite.
template <std::size_t N>
double SpectralNormBound(const IntervalMatrix<N>& M, std::initializer_list<double> factors = {
                                                         1.0 + 1e-9, 1.0 + 1e-6, 1.0 + 1e-3}) {
  IntervalMatrix<N> mtm{};
  double estimate = 0.0;
  if (!internal::GramAndEstimate(M, &mtm, &estimate)) return INFINITY;
  for (const double factor : factors) {
    const double s = estimate * factor + 1e-12;
    if (internal::DominatesGram(mtm, s)) return Interval(s).hi();
  }
  return INFINITY;
}

/// The same bound, as tight as the Cholesky test allows: the least s (to 1e-9 relative, by
/// bisection) in [estimate, 4 estimate + 1e-12] that passes it; INFINITY when none does.
template <std::size_t N>
double TightSpectralNormBound(const IntervalMatrix<N>& M) {
  IntervalMatrix<N> mtm{};
  double estimate = 0.0;
  if (!internal::GramAndEstimate(M, &mtm, &estimate)) return INFINITY;
  double lo = estimate;
  double hi = 4.0 * estimate + 1e-12;
  if (!internal::DominatesGram(mtm, hi)) return INFINITY;
  while (hi - lo > 1e-9 * hi) {
    const double mid = 0.5 * (lo + hi);
    (internal::DominatesGram(mtm, mid) ? hi : lo) = mid;
  }
  return Interval(hi).hi();
}

}  // namespace shoal::proofs
