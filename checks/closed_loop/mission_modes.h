#pragma once
/// @file
/// The planners' split of a mission into modes (one per curvature, in order of first use) and
/// segments (each a mode and its duration at the mission's speed): checks/closed_loop/plan.cc
/// and checks/sampled/heading_plan.cc.

#include <algorithm>
#include <vector>

#include "core/guidance/mission.h"

namespace shoal::checks {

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
