#pragma once
// The Prop. 4.6 inputs the certifier's and the independent checker's tests share.

#include "proofs/prop46.h"

namespace shoal::testing {

/// Station keeping with delta = -0.5 m and K = I: no inputs (the target is at rest, no current,
/// exact estimate). Sampling shows V_dot <= -0.1 V or so on small level sets.
inline proofs::Prop46Inputs Prop46StationKeeping(double level) {
  proofs::Prop46Inputs in;
  in.k11 = in.k22 = 1.0;
  in.delta = -0.5;
  in.d_hat = in.d_hat_lateral = in.d_tilde = in.d_hat_dot = 0.0;
  in.level = in.level_outer = level;
  in.max_boxes = 1000000;
  return in;
}

/// The thesis's S1 gains and the S1 inputs: |d_hat| = 0.5 m/s, |pd_ddot| = 0.5^2 / 10 m/s^2.
inline proofs::Prop46Inputs Prop46S1Inputs(double level) {
  proofs::Prop46Inputs in;
  in.d_hat = in.d_hat_lateral = 0.5;
  in.d_hat_dot = 0.025;
  in.level = in.level_outer = level;
  in.max_boxes = 200000;
  return in;
}

}  // namespace shoal::testing
