// Bad parameters handed to the library directly (issue 9): each is refused where it enters
// with a ParameterError naming the field and what is allowed.
#include <complex>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "core/common/validate.h"
#include "core/control/inner_loop.h"
#include "core/control/outer_loop.h"
#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/model/medusa_model.h"

namespace shoal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ParameterCase {
  std::string name;
  std::function<void()> call;
  std::string fragment;  // must appear in the ParameterError's message
};

using Poles = std::array<std::complex<double>, 4>;

OuterLoopGains<double> Gains(double k12, double k21, double n, double delta) {
  OuterLoopGains<double> g;
  g.K << 0.5, k12, k21, 0.5;
  g.n = n;
  g.delta = delta;
  return g;
}

MedusaParameters<double> Model(const std::function<void(MedusaParameters<double>*)>& edit) {
  MedusaParameters<double> p;
  edit(&p);
  return p;
}

TEST_CASE("ParameterFaults: bad gains, poles, masses and formation parameters are named",
          "[hardening]") {
  const ObserverGain good_Ko =
      PlaceObserverPoles(ObserverKind::kUpperCurrent, MakeDampedPoles(0.7, 0.7, 1.4)).Ko;
  ObserverGain nan_Ko = good_Ko;
  nan_Ko(0, 0) = kNaN;
  const std::vector<ParameterCase> cases = {
      {"delta = 0", [] { ValidateOuterLoopGains(Gains(0, 0, 5, 0.0)); }, "controller.delta = 0"},
      {"n = 0", [] { ValidateOuterLoopGains(Gains(0, 0, 0.0, -0.02)); }, "controller.n = 0"},
      {"n < 0", [] { ValidateOuterLoopGains(Gains(0, 0, -1.0, -0.02)); }, "controller.n = -1"},
      {"K indefinite", [] { ValidateOuterLoopGains(Gains(2, 2, 5, -0.02)); }, "positive definite"},
      {"K not symmetric", [] { ValidateOuterLoopGains(Gains(0.1, 0, 5, -0.02)); }, "controller.K"},
      {"a controller built on K = NaN",
       [] { OuterLoopController<double>(Gains(kNaN, kNaN, 5, -0.02)); }, "controller.K"},
      {"a complex pole without its conjugate",
       [] {
         PlaceObserverPoles(ObserverKind::kUpperCurrent,
                            Poles{{{-1, 1}, {-1, 2}, {-2, 0}, {-3, 0}}});
       },
       "unplaceable: complex poles must come in conjugate pairs"},
      {"an unstable pole",
       [] {
         PlaceObserverPoles(ObserverKind::kLowerDisturbance,
                            Poles{{{1, 0}, {-1, 0}, {-2, 0}, {-3, 0}}});
       },
       "unstable request"},
      {"a pole on the imaginary axis",
       [] {
         PlaceObserverPoles(ObserverKind::kUpperCurrent,
                            Poles{{{0, 1}, {0, -1}, {-2, 0}, {-3, 0}}});
       },
       "unstable request"},
      {"a NaN pole",
       [] {
         PlaceObserverPoles(ObserverKind::kUpperCurrent,
                            Poles{{{kNaN, 0}, {-1, 0}, {-2, 0}, {-3, 0}}});
       },
       "observer.poles[0]"},
      {"damping 0", [] { MakeDampedPoles(0.0, 0.7, 1.4); }, "observer.damping"},
      {"observer step 0",
       [good_Ko] { DiscreteObserver(ObserverKind::kUpperCurrent, good_Ko, 0.0); }, "observer.step"},
      {"observer gain NaN",
       [nan_Ko] { DiscreteObserver(ObserverKind::kUpperCurrent, nan_Ko, 0.1); }, "observer.Ko"},
      {"an observer bound for an unstable L",
       [] {
         CalcObserverBound(Eigen::Matrix4d::Identity(), Eigen::Matrix4d::Identity(), 0.5, 0.1);
       },
       "observer_bound.L"},
      {"an observer bound with Q not positive definite",
       [good_Ko] {
         CalcObserverBound(MakeObserverMatrices(ObserverKind::kUpperCurrent).A -
                               good_Ko * MakeObserverMatrices(ObserverKind::kUpperCurrent).C,
                           -Eigen::Matrix4d::Identity(), 0.5, 0.1);
       },
       "observer_bound.Q"},
      {"zero mass",
       [] { ValidateMedusaParameters(Model([](MedusaParameters<double>* p) { p->m = 0.0; })); },
       "m = 0"},
      {"zero m_u (m = X_udot)",
       [] {
         ValidateMedusaParameters(Model([](MedusaParameters<double>* p) { p->X_udot = p->m; }));
       },
       "m_u"},
      {"zero yaw inertia",
       [] { ValidateMedusaParameters(Model([](MedusaParameters<double>* p) { p->Iz = 0.0; })); },
       "Iz = 0"},
      {"a positive drag",
       [] { ValidateMedusaParameters(Model([](MedusaParameters<double>* p) { p->X_u = 1.0; })); },
       "X_u"},
      {"a NaN mass",
       [] { ValidateMedusaParameters(Model([](MedusaParameters<double>* p) { p->m = kNaN; })); },
       "m = nan"},
      {"strategy 3 with dx = 0", [] { ValidateStrategy3(0.0, 0.0, Strategy3Options{}); },
       "formation.dx = 0"},
      {"strategy 3 with dy = NaN", [] { ValidateStrategy3(10.0, kNaN, Strategy3Options{}); },
       "formation.dy = nan"},
      {"strategy 3 with min_speed = 0",
       [] {
         Strategy3Options o;
         o.min_speed = 0.0;
         Strategy3PathGenerator(10.0, 0.0, o);
       },
       "min_speed"},
  };
  for (const ParameterCase& c : cases) {
    DYNAMIC_SECTION(c.name) { REQUIRE_THROWS_WITH(c.call(), Catch::Contains(c.fragment)); }
  }
}

}  // namespace
}  // namespace shoal
