#pragma once
// Helpers for the worst-case search's tests (tests/checks/worst_case*_test.cpp): seeded points of
// a parameter space and the gradient check against central differences.

#include <random>

#include <catch2/catch.hpp>

#include "checks/worst_case/search.h"

namespace shoal::testing {

/// A seeded point of the space: each parameter scale * U(-1, 1) * its upper bound, projected.
/// (std::mt19937_64 is specified to the bit; the distribution's use of it is the library's, so
/// the point may differ across standard libraries, the checks made at it do not.)
inline Eigen::VectorXd SeededPoint(const checks::ParameterSpace& space, unsigned seed,
                                   double scale = 0.7) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd p(space.lower.size());
  for (int i = 0; i < p.size(); ++i) p(i) = scale * unit(rng) * space.upper(i);
  return checks::ProjectToSpace(space, p);
}

/// The gradient of the peak interpolant at tau (checks::EvaluatePeakInterpolant) against central
/// differences of its value, one parameter at a time with the step step(i), to a relative 1e-4
/// and an absolute 1e-6 (1 + the largest |partial|). Returns the gradient; d/dtau in *grad_tau.
template <typename Step>
Eigen::VectorXd RequirePeakGradientMatchesDifferences(const checks::SampledProblem& problem,
                                                      const Eigen::VectorXd& p, double tau,
                                                      Step step, double* grad_tau = nullptr) {
  Eigen::VectorXd grad;
  double d_tau = 0.0;
  checks::EvaluatePeakInterpolant(problem, p, tau, &grad, &d_tau);
  const double scale = grad.cwiseAbs().maxCoeff();
  for (int i = 0; i < p.size(); ++i) {
    const double h = step(i);
    Eigen::VectorXd plus = p, minus = p;
    plus(i) += h;
    minus(i) -= h;
    const double fd = (checks::EvaluatePeakInterpolant(problem, plus, tau, nullptr, nullptr) -
                       checks::EvaluatePeakInterpolant(problem, minus, tau, nullptr, nullptr)) /
                      (2 * h);
    INFO("parameter " << i);
    REQUIRE(grad(i) == Approx(fd).margin(1e-6 * (1.0 + scale)).epsilon(1e-4));
  }
  if (grad_tau != nullptr) *grad_tau = d_tau;
  return grad;
}

}  // namespace shoal::testing
