#pragma once
/// @file
/// The vehicle-model interface: what the laws, the simulation and the sensors need of a vehicle's
/// dynamics, the concept a model type satisfies, and `VehicleModel<T>`, the runtime choice of one
/// of the registered models (a scenario's `model: {type: ...}`).
///
/// A model type P (templated on the scalar T) satisfies `VehicleDynamics<P, T>` with free
/// functions found by argument-dependent lookup:
/// - `CalcNuDot(p, nu, tau)`: nu_dot = [u_dot, v_dot, r_dot] under tau = [tau_u, tau_r] (the sway
///   row unactuated), the model's (3.12)-(3.13);
/// - `CalcSurgeYawDamping(p, nu, w_u, w_r)`, `CalcSurgeYawCoriolis(p, nu, w_u, w_r)`: rows surge
///   and yaw of D(nu) w and C(nu) w for w = [w_u, 0, w_r] (the feedforwards of (4.21), (4.22) and
///   (6.4)-(6.5));
/// - `CalcInertiaTimes(p, w)`: M w (the inertia of (4.21) and of V in (4.29));
/// and, in double, `ValidateModel(p)` (ParameterError naming the field), `CalcSteadySurge(p,
/// tau_u)` (the steady surge under a constant force, the RPM surge estimate of Sec. 6.1), the
/// members `kName`, `kDescription`, `ForEachField(p, f)` (the scenario file's keys, in order) and
/// `cast<U>()`.
///
/// Adding a model: a header with its parameters and those functions (cybership2_model.h is the
/// example), its name in `VehicleModelVariant` below; the scenario reader and writer, validation,
/// the laws and the simulation take it from there. The certificates (proofs/) are written for the
/// MEDUSA's (3.13) and refuse other models (`RequireMedusa`).

#include <functional>
#include <concepts>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "core/math/scalar.h"
#include "core/model/cybership2_model.h"
#include "core/model/kinematics.h"
#include "core/model/medusa_model.h"

namespace shoal {

/// The dynamics a vehicle model provides, on scalar T.
template <typename P, typename T>
concept VehicleDynamics = requires(const P& p, const Vector3<T>& nu, const Vector2<T>& tau,
                                   const T& w) {
  { CalcNuDot(p, nu, tau) } -> std::convertible_to<Vector3<T>>;
  { CalcSurgeYawDamping(p, nu, w, w) } -> std::convertible_to<Vector2<T>>;
  { CalcSurgeYawCoriolis(p, nu, w, w) } -> std::convertible_to<Vector2<T>>;
  { CalcInertiaTimes(p, nu) } -> std::convertible_to<Vector3<T>>;
};

/// What a model type provides in double: validation, the steady surge and its file keys.
template <typename P>
concept VehicleModelParameters = VehicleDynamics<P, double> &&
    requires(const P& p, P& q, double x) {
  { P::kName } -> std::convertible_to<std::string_view>;
  { P::kDescription } -> std::convertible_to<std::string_view>;
  ValidateModel(p);
  { CalcSteadySurge(p, x) } -> std::convertible_to<double>;
  P::ForEachField(q, [](const char*, double&) {});
};

/// The registered models, in the order `type` names them. MEDUSA first: the default.
template <typename T>
using VehicleModelVariant = std::variant<MedusaParameters<T>, CyberShip2Parameters<T>>;

/// One vehicle's model: any registered model type, chosen at run time. Copyable, and its
/// functions dispatch to the model's own (no allocation, no exception). Default: the MEDUSA of
/// Table 3.2.
// The implicit moves are noexcept(false) for the AutoDiff scalars only because Eigen's
// AutoDiffScalar does not declare its moves noexcept; they move a derivative vector and do not
// throw.
template <typename T = double>
class VehicleModel {  // NOLINT(bugprone-exception-escape)
 public:
  using Variant = VehicleModelVariant<T>;

  VehicleModel() = default;
  /// From any registered model's parameters (implicit: a MedusaParameters<T> is a VehicleModel<T>).
  template <typename P>
  requires std::is_constructible_v<Variant, const P&> &&
      (!std::is_same_v<std::remove_cvref_t<P>, VehicleModel>)VehicleModel(const P& p)
      : model_(p) {}  // NOLINT(google-explicit-constructor)

  /// The registered name of the model (`medusa`, `cybership2`).
  std::string_view name() const {
    return Visit([](const auto& p) { return std::string_view(p.kName); });
  }
  std::string_view description() const {
    return Visit([](const auto& p) { return std::string_view(p.kDescription); });
  }

  /// The parameters when the model is a P, else nullptr.
  template <typename P>
  const P* get_if() const {
    return std::get_if<P>(&model_);
  }
  template <typename P>
  P* get_if() {
    return std::get_if<P>(&model_);
  }
  /// The MEDUSA's parameters, or nullptr for another model.
  const MedusaParameters<T>* medusa() const { return get_if<MedusaParameters<T>>(); }
  MedusaParameters<T>* medusa() { return get_if<MedusaParameters<T>>(); }

  const Variant& variant() const { return model_; }

  /// f(parameters) on the model held. An if-chain on the index rather than std::visit (a table of
  /// function pointers), so that the model's functions can be inlined into the laws and the
  /// integrator; measured against the build before the interface, BM_SimulateS1 is unchanged
  /// within the machine's spread (bench/README.md). Every alternative's f must return one type.
  template <typename F>
  decltype(auto) Visit(F&& f) const {
    return VisitFrom<0>(model_, f);
  }
  template <typename F>
  decltype(auto) Visit(F&& f) {
    return VisitFrom<0>(model_, f);
  }

  template <typename U>
  VehicleModel<U> cast() const {
    return Visit([](const auto& p) { return VehicleModel<U>(p.template cast<U>()); });
  }

 private:
  template <std::size_t I, typename V, typename F>
  static decltype(auto) VisitFrom(V& model, F& f) {
    if constexpr (I + 1 < std::variant_size_v<Variant>) {
      if (model.index() == I) return f(*std::get_if<I>(&model));
      return VisitFrom<I + 1>(model, f);
    } else {
      return f(*std::get_if<I>(&model));
    }
  }

  Variant model_;
};

template <typename T>
Vector3<T> CalcNuDot(const VehicleModel<T>& m, const Vector3<T>& nu, const Vector2<T>& tau) {
  return m.Visit([&](const auto& p) -> Vector3<T> { return CalcNuDot(p, nu, tau); });
}
template <typename T>
Vector2<T> CalcSurgeYawDamping(const VehicleModel<T>& m, const Vector3<T>& nu, const T& w_u,
                               const T& w_r) {
  return m.Visit([&](const auto& p) -> Vector2<T> { return CalcSurgeYawDamping(p, nu, w_u, w_r); });
}
template <typename T>
Vector2<T> CalcSurgeYawCoriolis(const VehicleModel<T>& m, const Vector3<T>& nu, const T& w_u,
                                const T& w_r) {
  return m.Visit(
      [&](const auto& p) -> Vector2<T> { return CalcSurgeYawCoriolis(p, nu, w_u, w_r); });
}
template <typename T>
Vector3<T> CalcInertiaTimes(const VehicleModel<T>& m, const Vector3<T>& w) {
  return m.Visit([&](const auto& p) -> Vector3<T> { return CalcInertiaTimes(p, w); });
}

/// @throws ParameterError naming the field (e.g. "model.m = -1: must be finite and > 0").
void ValidateModel(const VehicleModel<double>& m);
double CalcSteadySurge(const VehicleModel<double>& m, double tau_u);

/// The registered names, comma-separated (for error messages): "medusa, cybership2".
std::string VehicleModelNames();
/// The default parameters of the registered model `name`.
/// @throws ParameterError naming `field`, the value and the registered names when there is none.
VehicleModel<double> MakeVehicleModel(std::string_view name, std::string_view field);

/// True when a model map whose keys are those for which `has(key)` holds would mix two models:
/// `model` is another model than the default (the MEDUSA) and the map holds every key of the
/// default and none of `model`'s own: the default's numbers under another type (what `--set
/// 'vehicles[0].model.type=cybership2'` on a written scenario gives). The scenario reader and the
/// Python binding refuse such a map.
bool MixesDefaultModel(const VehicleModel<double>& model,
                       const std::function<bool(std::string_view)>& has);

/// The MEDUSA's parameters of `m`.
/// @throws ParameterError naming `field` when `m` is another model: `what` says who needs the
/// MEDUSA (e.g. "the closed-loop certificate is written for the MEDUSA's (3.13)").
const MedusaParameters<double>& RequireMedusa(const VehicleModel<double>& m, std::string_view field,
                                              std::string_view what);

static_assert(VehicleModelParameters<MedusaParameters<double>>);
static_assert(VehicleModelParameters<CyberShip2Parameters<double>>);
static_assert(VehicleDynamics<VehicleModel<double>, double>);

}  // namespace shoal
