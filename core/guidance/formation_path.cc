#include "core/guidance/formation_path.h"

#include <algorithm>
#include <cmath>

#include "core/common/validate.h"

namespace shoal {

void ValidateStrategy3(double dx, double dy, const Strategy3Options& options,
                       const std::string& prefix) {
  RequirePositive(prefix + ".dx", dx);
  RequireFinite(prefix + ".dy", dy);
  RequirePositive(prefix + ".min_speed", options.min_speed);
  RequirePositive(prefix + ".max_curvature", options.max_curvature);
  if (!(std::isfinite(options.max_speed) && options.max_speed > options.min_speed)) {
    ThrowParameterError(prefix + ".max_speed", FormatValue(options.max_speed),
                        "must be finite and > min_speed = " + FormatValue(options.min_speed));
  }
  RequirePositive(prefix + ".merge_tolerance", options.merge_tolerance);
}

template class BasicStrategy3PathGenerator<double>;

template double Sinc<double>(const double&);
template AutoDiffXd Sinc<AutoDiffXd>(const AutoDiffXd&);
template Vector2<double> CalcArcChord<double>(const double&, const double&, const double&);
template Vector2<AutoDiffXd> CalcArcChord<AutoDiffXd>(const AutoDiffXd&, const AutoDiffXd&,
                                                      const AutoDiffXd&);
template double CalcLeaderCurvature<double>(const double&, const double&,
                                            const Strategy3Options&);
template AutoDiffXd CalcLeaderCurvature<AutoDiffXd>(const AutoDiffXd&, const AutoDiffXd&,
                                                    const Strategy3Options&);
template FormationTarget<double> CalcStrategy1Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&, const double&);
template FormationTarget<AutoDiffXd> CalcStrategy1Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&, const AutoDiffXd&);
template FormationTarget<double> CalcStrategy2Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&);
template FormationTarget<AutoDiffXd> CalcStrategy2Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&);
template FormationTarget<double> CalcStrategy3Target<double>(const LeaderBroadcast<double>&,
                                                             const Vector2<double>&,
                                                             const double&, const double&,
                                                             const double&,
                                                             const Strategy3Options&);
template FormationTarget<AutoDiffXd> CalcStrategy3Target<AutoDiffXd>(
    const LeaderBroadcast<AutoDiffXd>&, const Vector2<AutoDiffXd>&, const AutoDiffXd&,
    const AutoDiffXd&, const AutoDiffXd&, const Strategy3Options&);

}  // namespace shoal
