#pragma once
// Random boxes and points of the closed-loop certificate's band search (y = [z_0 .. z_4, r]), for
// the properties that hold its enclosures to its functions (tests/proofs/closed_loop_test.cpp,
// sampled_cert_test.cpp). Drawn with rapidcheck: call inside rc::prop.

#include <array>
#include <cstddef>

#include <rapidcheck.h>

#include "proofs/certificate.h"
#include "proofs/closed_loop.h"

namespace shoal::testing {

struct BandBox {
  std::array<proofs::Bounds, 6> box;
  std::array<double, 6> lo{};
  std::array<double, 6> hi{};
};

/// A box of y within 0.3 of the mode's centre in z (r: 0.3 / U_55 of its centre), 0.1 % to 20 % of
/// that wide.
inline BandBox RandomBandBox(const proofs::ClosedLoopMode& mode) {
  BandBox b;
  for (std::size_t d = 0; d < 6; ++d) {
    const double reach = d < 5 ? 0.3 : 0.3 / mode.factor(5, 5);
    const double centre =
        (d < 5 ? 0.0 : mode.centre(5)) + reach * (*rc::gen::inRange(-1000, 1000) / 1000.0);
    const double half = reach * (*rc::gen::inRange(1, 200) / 1000.0);
    b.lo[d] = centre - half;
    b.hi[d] = centre + half;
    b.box[d] = {b.lo[d], b.hi[d]};
  }
  return b;
}

/// A point of the box, and its |z|^2 (the search cuts the box to |z|^2 <= level_hi: points beyond
/// are not claimed).
inline std::array<double, 6> RandomPointIn(const BandBox& b, const proofs::ClosedLoopMode& mode,
                                           double* z2) {
  std::array<double, 6> y{};
  *z2 = 0.0;
  for (std::size_t d = 0; d < 6; ++d) {
    y[d] = b.lo[d] + (b.hi[d] - b.lo[d]) * (*rc::gen::inRange(0, 1001) / 1000.0);
    const double z = d < 5 ? y[d] : mode.factor(5, 5) * (y[d] - mode.centre(5));
    *z2 += z * z;
  }
  return y;
}

}  // namespace shoal::testing
