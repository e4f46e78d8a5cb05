#pragma once
// Prop. 4.2's inputs for the thesis's S1 gains (K = 0.5 I, n = 5, delta = -0.02 m, theta = 0.5)
// with the bounds u~ = 0.005, v = 0.02 m/s, d~ = 0, for the checker and Coq export tests.
#include "core/control/outer_loop.h"
#include "proofs/prop42.h"

namespace shoal::proofs::testing {

inline Prop42Inputs ThesisProp42Inputs() {
  OuterLoopGains<double> g;
  g.K << 0.5, 0.0, 0.0, 0.5;
  g.n = 5.0;
  g.delta = -0.02;
  Prop42Inputs in = Prop42InputsFromGains(g, 0.5);
  in.u_tilde = 0.005;
  in.v = 0.02;
  in.d_tilde = 0.0;
  return in;
}

}  // namespace shoal::proofs::testing
