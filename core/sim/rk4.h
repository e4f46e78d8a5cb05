#pragma once
/// @file
/// Fixed-step classical Runge-Kutta integration, allocation-free for fixed-size states.

namespace shoal {

/// One RK4 step of x_dot = f(t, x) from t to t + h. `State` is a fixed-size Eigen vector (or
/// any type with + and scalar *); `f(t, x)` returns a State. No allocation for fixed sizes.
template <typename State, typename Scalar, typename F>
State Rk4Step(F&& f, const Scalar& t, const State& x, const Scalar& h) {
  const Scalar half = h / Scalar(2.0);
  const State k1 = f(t, x);
  const State k2 = f(t + half, State(x + k1 * half));
  const State k3 = f(t + half, State(x + k2 * half));
  const State k4 = f(t + h, State(x + k3 * h));
  return State(x + (k1 + k2 * Scalar(2.0) + k3 * Scalar(2.0) + k4) * (h / Scalar(6.0)));
}

/// The same step with k1 = f(t, x) given (a caller that has already evaluated the field at the
/// step's start): the same result, bit for bit, with one evaluation fewer.
template <typename State, typename Scalar, typename F>
State Rk4StepFrom(F&& f, const Scalar& t, const State& x, const State& k1, const Scalar& h) {
  const Scalar half = h / Scalar(2.0);
  const State k2 = f(t + half, State(x + k1 * half));
  const State k3 = f(t + half, State(x + k2 * half));
  const State k4 = f(t + h, State(x + k3 * h));
  return State(x + (k1 + k2 * Scalar(2.0) + k3 * Scalar(2.0) + k4) * (h / Scalar(6.0)));
}

}  // namespace shoal
