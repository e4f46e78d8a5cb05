#include "core/control/outer_loop.h"

#include <string>

#include "core/common/validate.h"

namespace shoal {

namespace {
std::string FormatMatrix(const Matrix2<double>& K) {
  return "[[" + FormatValue(K(0, 0)) + ", " + FormatValue(K(0, 1)) + "], [" + FormatValue(K(1, 0)) +
         ", " + FormatValue(K(1, 1)) + "]]";
}
}  // namespace

void ValidateOuterLoopGains(const OuterLoopGains<double>& g, const std::string& prefix) {
  if (!std::isfinite(g.delta) || !(g.delta < 0.0)) {
    ThrowParameterError(
        prefix + ".delta", FormatValue(g.delta),
        g.delta == 0.0 ? "makes Gamma = diag(1, -delta) singular; delta must be finite and < 0"
                       : "must be finite and < 0 (the controlled point lies |delta| ahead, (4.6))");
  }
  RequirePositive(prefix + ".n", g.n);
  const Matrix2<double>& K = g.K;
  if (!K.allFinite()) {
    ThrowParameterError(prefix + ".K", FormatMatrix(K), "must be finite");
  }
  const double scale = K.cwiseAbs().maxCoeff();
  if (std::abs(K(0, 1) - K(1, 0)) > 1e-12 * scale) {
    ThrowParameterError(prefix + ".K", FormatMatrix(K), "must be symmetric (K = K^T)");
  }
  // Sylvester's criterion on the symmetric part.
  const double k01 = 0.5 * (K(0, 1) + K(1, 0));
  if (!(K(0, 0) > 0.0) || !(K(0, 0) * K(1, 1) - k01 * k01 > 0.0)) {
    ThrowParameterError(prefix + ".K", FormatMatrix(K), "must be positive definite");
  }
}

SHOAL_DEFINE_TEMPLATES_ON_DEFAULT_SCALARS(SHOAL_OUTER_LOOP_TEMPLATES)

}  // namespace shoal
