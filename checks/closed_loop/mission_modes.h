#pragma once
/// @file
/// What the mission planners (checks/closed_loop/plan.cc, checks/sampled/heading_plan.cc) share:
/// the vehicle checks every mission certificate makes, and the split of a mission into modes (one
/// per curvature, in order of first use) and segments (each a mode and its duration at the
/// mission's speed).

#include <algorithm>
#include <string>
#include <vector>

#include "core/common/validate.h"
#include "core/guidance/mission.h"
#include "core/sim/scenario.h"

namespace shoal::checks {

/// The vehicle `index` of the scenario for a mission certificate; *field is "vehicles[index]".
/// @throws ParameterError naming the field: no such vehicle (`--vehicle`), or not a mission leader.
inline const VehicleConfig& MissionLeader(const Scenario& scenario, std::size_t index,
                                          std::string* field) {
  if (index >= scenario.vehicles.size()) {
    ThrowParameterError(
        "--vehicle", std::to_string(index),
        "must be < " + std::to_string(scenario.vehicles.size()) + " (the scenario's vehicles)");
  }
  const VehicleConfig& v = scenario.vehicles[index];
  *field = "vehicles[" + std::to_string(index) + "]";
  if (v.role != VehicleRole::kLeader) {
    ThrowParameterError(*field + ".role", "follower",
                        "must be a mission leader: a follower's target is another vehicle, not a "
                        "mission of lines and arcs");
  }
  return v;
}

/// @throws ParameterError naming `field`.perturbation when the vehicle has a scheduled current,
/// estimate error or manoeuvre: no mission certificate covers one.
inline void RequireNoSchedule(const VehicleConfig& v, const std::string& field) {
  if (v.perturbation.kind != PerturbationSchedule::Kind::kNone ||
      !v.perturbation.manoeuvre.empty()) {
    ThrowParameterError(field + ".perturbation", "(scheduled)",
                        "must be none: a scheduled current, estimate error or manoeuvre is not "
                        "covered by the certificate");
  }
}

/// `Mode` has a `curvature`; `Segment` is {int mode; double duration}.
template <typename Mode, typename Segment>
void SplitByCurvature(const Mission& mission, std::vector<Mode>* modes,
                      std::vector<Segment>* segments) {
  for (const shoal::Segment& s : mission.segments()) {
    const auto it = std::find_if(modes->begin(), modes->end(),
                                 [&](const Mode& m) { return m.curvature == s.curvature; });
    const int mode = static_cast<int>(it - modes->begin());
    if (it == modes->end()) {
      Mode m;
      m.curvature = s.curvature;
      modes->push_back(m);
    }
    segments->push_back({mode, s.length / mission.speed()});
  }
}

}  // namespace shoal::checks
