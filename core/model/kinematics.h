#pragma once
/// @file
/// The vehicle state and the kinematics (3.11) with a constant current, for any vehicle model
/// (core/model/vehicle_model.h): the model supplies the body-frame accelerations nu_dot.
/// Templated on the scalar.

#include "core/math/scalar.h"

namespace shoal {

/// Vehicle state x = [x, y, psi, u, v, r]: position in {I} (NED, m), heading (rad, clockwise
/// from North), and body velocities relative to the water.
template <typename T>
using VehicleState = Vector6<T>;

/// Full state derivative: kinematics (3.11) p_dot = R(psi) [u, v] + Vc, psi_dot = r, and the
/// model's dynamics nu_dot = CalcNuDot(p, nu, tau) ((3.12)-(3.13) for the MEDUSA), with
/// R = R(psi) given (for a caller that has it already).
/// @param current_I constant current Vc in {I} (m/s).
template <typename T, typename Model>
VehicleState<T> CalcStateDerivative(const Model& p, const VehicleState<T>& x, const Vector2<T>& tau,
                                    const Vector2<T>& current_I, const Matrix2<T>& R) {
  const Vector3<T> nu = x.template tail<3>();
  VehicleState<T> x_dot;
  x_dot.template head<2>() = R * Vector2<T>(x(3), x(4)) + current_I;
  x_dot(2) = x(5);
  x_dot.template tail<3>() = CalcNuDot(p, nu, tau);
  return x_dot;
}

/// The full state derivative with R(psi) computed here (the same result, bit for bit).
template <typename T, typename Model>
VehicleState<T> CalcStateDerivative(const Model& p, const VehicleState<T>& x, const Vector2<T>& tau,
                                    const Vector2<T>& current_I) {
  return CalcStateDerivative(p, x, tau, current_I, Rotation(x(2)));
}

}  // namespace shoal
