// libFuzzer harness: a stream of measurements (any doubles: NaN, Inf, huge, out of order)
// into the strategy-3 path generator, the range localisation and the discrete observer.
// Findings are crashes, undefined behaviour, and broken documented guarantees, checked with
// __builtin_trap: Mp is always finite (LocaliseFromRanges), the generator's offset and pd_dot
// are finite for every input (non-finite broadcasts are ignored), and the observer's state is
// finite while its inputs are bounded.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "core/estimation/observer.h"
#include "core/guidance/formation_path.h"
#include "core/guidance/range_only.h"

namespace {

void Require(bool condition) {
  if (!condition) __builtin_trap();
}

// Mostly plausible values (so the fuzzer reaches the interesting branches), sometimes any
// double at all.
double Value(FuzzedDataProvider& in, double scale) {
  if (in.ConsumeBool()) return in.ConsumeFloatingPoint<double>();
  return in.ConsumeFloatingPointInRange<double>(-scale, scale);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  static const shoal::ObserverDesign design = shoal::PlaceObserverPoles(
      shoal::ObserverKind::kLowerDisturbance, shoal::MakeDampedPoles(0.7, 0.7, 1.4));
  shoal::Strategy3PathGenerator generator(10.0,
                                          in.ConsumeFloatingPointInRange<double>(-20.0, 20.0));
  shoal::DiscreteObserver observer(design, 0.2);
  double t = 0.0;
  bool bounded = true;  // every observer input so far finite and below 1e6
  while (in.remaining_bytes() > 0) {
    switch (in.ConsumeIntegralInRange<int>(0, 2)) {
      case 0: {
        t += in.ConsumeBool() ? Value(in, 5.0) : 0.2;
        const shoal::LeaderBroadcast<double> b{Value(in, 2.0), Value(in, 10.0), Value(in, 1.0)};
        generator.AddBroadcast(t, b);
        const shoal::Vector2<double> usbl_B(Value(in, 100.0), Value(in, 100.0));
        const shoal::FormationTarget<double> target = generator.CalcTarget(usbl_B, Value(in, 10.0));
        Require(target.offset_I.allFinite() && target.pd_dot_I.allFinite());
        break;
      }
      case 1: {
        const shoal::Localisation loc = shoal::LocaliseFromRanges(
            Value(in, 50.0), Value(in, 50.0), Value(in, 50.0),
            in.ConsumeIntegralInRange<int>(-2, 2), in.ConsumeBool() ? 0.5 : Value(in, 1.0));
        Require(loc.Mp.allFinite() && std::isfinite(loc.violation));
        break;
      }
      default: {
        const shoal::Vector2<double> z(Value(in, 2.0), Value(in, 2.0));
        const shoal::Vector2<double> y(Value(in, 100.0), Value(in, 100.0));
        const bool finite = z.allFinite() && y.allFinite();
        if (finite && (z.cwiseAbs().maxCoeff() > 1e6 || y.cwiseAbs().maxCoeff() > 1e6))
          bounded = false;
        const long skipped = observer.skipped_updates();
        observer.Step(z, y);
        Require(observer.skipped_updates() == skipped + (finite ? 0 : 1));
        if (bounded) Require(observer.state().allFinite());
      }
    }
  }
  return 0;
}
