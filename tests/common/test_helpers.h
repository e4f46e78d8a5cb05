#pragma once
// Shared helpers for the unit tests: AutoDiff seeding and central differences.

#include <functional>

#include <Eigen/Core>

#include "core/math/scalar.h"

namespace shoal::testing {

/// x as AutoDiff variables: x[i] has the unit derivative e_i of size x.size().
inline Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> MakeAutoDiffVariables(
    const Eigen::VectorXd& x) {
  Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1> out(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    out(i) = AutoDiffXd(x(i), Eigen::VectorXd::Unit(x.size(), i));
  }
  return out;
}

/// d x / d (variable i); an AutoDiff constant carries no derivative vector, which means zero.
inline double Partial(const AutoDiffXd& x, Eigen::Index i) {
  return x.derivatives().size() > i ? x.derivatives()(i) : 0.0;
}

/// Central-difference Jacobian of f at x with step h.
inline Eigen::MatrixXd CentralDifferenceJacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd jac(f0.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd xp = x, xm = x;
    xp(i) += h;
    xm(i) -= h;
    jac.col(i) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return jac;
}

/// Rows are the derivatives of the AutoDiff outputs.
inline Eigen::MatrixXd AutoDiffJacobian(const Eigen::Matrix<AutoDiffXd, Eigen::Dynamic, 1>& y,
                                        Eigen::Index variables) {
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(y.size(), variables);
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y(i).derivatives().size() == variables) jac.row(i) = y(i).derivatives().transpose();
  }
  return jac;
}

}  // namespace shoal::testing
