#include "core/model/vehicle_model.h"

#include <string>
#include <utility>

#include "core/common/validate.h"

namespace shoal {

void ValidateModel(const VehicleModel<double>& m) {
  m.Visit([](const auto& p) { ValidateModel(p); });
}

double CalcSteadySurge(const VehicleModel<double>& m, double tau_u) {
  return m.Visit([tau_u](const auto& p) { return CalcSteadySurge(p, tau_u); });
}

namespace {
template <std::size_t... I>
std::string Names(std::index_sequence<I...>) {
  std::string out;
  ((out += (I == 0 ? "" : ", "),
    out += std::variant_alternative_t<I, VehicleModelVariant<double>>::kName),
   ...);
  return out;
}
template <std::size_t... I>
bool Make(std::string_view name, VehicleModel<double>* out, std::index_sequence<I...>) {
  return ((std::variant_alternative_t<I, VehicleModelVariant<double>>::kName == name
               ? (*out = std::variant_alternative_t<I, VehicleModelVariant<double>>{}, true)
               : false) ||
          ...);
}
constexpr auto kAll = std::make_index_sequence<std::variant_size_v<VehicleModelVariant<double>>>{};
}  // namespace

std::string VehicleModelNames() { return Names(kAll); }

VehicleModel<double> MakeVehicleModel(std::string_view name, std::string_view field) {
  VehicleModel<double> out;
  if (!Make(name, &out, kAll))
    ThrowParameterError(field, std::string(name), "must be one of: " + VehicleModelNames());
  return out;
}

bool MixesDefaultModel(const VehicleModel<double>& model,
                       const std::function<bool(std::string_view)>& has) {
  if (model.medusa() != nullptr) return false;
  MedusaParameters<double> medusa;
  bool all_default = true;
  MedusaParameters<double>::ForEachField(
      medusa, [&](const char* name, double&) { all_default &= has(name); });
  bool any_own = false;
  VehicleModel<double> copy = model;
  copy.Visit([&](auto& p) {
    p.ForEachField(p, [&](const char* name, double&) {
      bool shared = false;
      MedusaParameters<double>::ForEachField(
          medusa, [&](const char* other, double&) { shared |= std::string_view(name) == other; });
      any_own |= !shared && has(name);
    });
  });
  return all_default && !any_own;
}

const MedusaParameters<double>& RequireMedusa(const VehicleModel<double>& m, std::string_view field,
                                              std::string_view what) {
  const MedusaParameters<double>* p = m.medusa();
  if (p == nullptr) {
    ThrowParameterError(field, std::string(m.name()), "must be medusa: " + std::string(what));
  }
  return *p;
}

}  // namespace shoal
