#pragma once
// Helpers for simulation tests: the mission's segments as time spans.

#include <vector>

#include "core/guidance/mission.h"
#include "core/sim/scenario.h"

namespace shoal::testing {

struct SegmentSpan {
  int segment;
  double t_start, t_end;
};

/// When the scenario's target is on each mission segment (s).
inline std::vector<SegmentSpan> Spans(const Scenario& s) {
  const Mission m(s.mission);
  std::vector<SegmentSpan> out;
  for (std::size_t i = 0; i < m.segments().size(); ++i) {
    const Segment& seg = m.segments()[i];
    out.push_back(
        {static_cast<int>(i), seg.s_start / m.speed(), (seg.s_start + seg.length) / m.speed()});
  }
  return out;
}

}  // namespace shoal::testing
