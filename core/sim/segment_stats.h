#pragma once
/// @file
/// Per-segment tracking statistics of one vehicle (SegmentSummary), shared by the continuous
/// simulation and the Ch. 6 sea-trial simulation.

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/guidance/mission.h"
#include "core/sim/simulation.h"

namespace shoal {

class SegmentStats {
 public:
  /// One sample at time t on `segment` of `mission`: |e|, |u - u_d|, |r - r_d| and the error
  /// of the vehicle's estimate (negative: none at this sample).
  void Add(const Mission& mission, int segment, double t, double e, double u_tilde, double r_tilde,
           double estimate_error) {
    if (acc_.empty() || acc_.back().summary.segment != segment) {
      Accumulator a;
      a.summary.segment = segment;
      a.summary.kind =
          mission.segments()[static_cast<std::size_t>(segment)].kind == SegmentSpec::Kind::kLine
              ? "line"
              : "arc";
      a.summary.t_start = t;
      acc_.push_back(a);
    }
    Accumulator& a = acc_.back();
    a.summary.max_e = std::max(a.summary.max_e, e);
    a.summary.final_e = e;
    a.summary.t_end = t;
    a.summary.max_u_tilde = std::max(a.summary.max_u_tilde, std::abs(u_tilde));
    a.summary.max_r_tilde = std::max(a.summary.max_r_tilde, std::abs(r_tilde));
    a.sum_e2 += e * e;
    ++a.count;
    if (estimate_error >= 0.0) {
      a.summary.has_estimate = true;
      a.summary.max_estimate_error = std::max(a.summary.max_estimate_error, estimate_error);
      a.summary.final_estimate_error = estimate_error;
    }
  }

  /// The summaries, RMS included.
  std::vector<SegmentSummary> Finish() const {
    std::vector<SegmentSummary> out;
    for (const Accumulator& a : acc_) {
      SegmentSummary s = a.summary;
      s.rms_e = std::sqrt(a.sum_e2 / static_cast<double>(std::max(1L, a.count)));
      out.push_back(s);
    }
    return out;
  }

 private:
  struct Accumulator {
    SegmentSummary summary;
    double sum_e2{0.0};
    long count{0};
  };
  std::vector<Accumulator> acc_;
};

}  // namespace shoal
