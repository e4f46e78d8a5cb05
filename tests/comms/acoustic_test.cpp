// The acoustic channel (core/comms/acoustic.h), the random streams (core/comms/random.h) and
// the sensor models (core/sensors/sensors.h).
#include <catch2/catch.hpp>
#include <rapidcheck.h>
#include <rapidcheck/catch.h>

#include <cmath>

#include "core/comms/acoustic.h"
#include "core/comms/random.h"
#include "core/common/validate.h"
#include "core/sensors/sensors.h"

namespace shoal {
namespace {

TEST_CASE(
    "Random: seeded streams repeat, differ between seeds and streams, and have the right moments",
    "[comms][random]") {
  Random a(42), b(42), c(43), d(DeriveSeed(42, 1));
  bool differ_seed = false;
  bool differ_stream = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.Next();
    REQUIRE(x == b.Next());
    differ_seed = differ_seed || x != c.Next();
    differ_stream = differ_stream || x != d.Next();
  }
  REQUIRE(differ_seed);
  REQUIRE(differ_stream);
  Random r(7);
  double sum = 0.0, sum2 = 0.0, uniform = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.Normal();
    sum += z;
    sum2 += z * z;
    const double u = r.Uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    uniform += u;
  }
  REQUIRE(std::abs(sum / n) < 0.01);  // 4.5 standard errors
  REQUIRE(std::abs(sum2 / n - 1.0) < 0.015);
  REQUIRE(std::abs(uniform / n - 0.5) < 0.003);
}

TEST_CASE("Acoustic: quantisation, loss, bursts and validation", "[comms][acoustic]") {
  REQUIRE(Quantize(0.26, 0.1) == Approx(0.3));
  REQUIRE(Quantize(-0.24, 0.1) == Approx(-0.2));
  REQUIRE(Quantize(1.234, 0.0) == 1.234);
  REQUIRE(std::isnan(Quantize(std::nan(""), 0.1)));
  rc::prop("a quantised value is within half a step", [] {
    const double x = *rc::gen::inRange(-100000000, 100000000) * 1e-3 + 1e-4;
    RC_ASSERT(std::abs(Quantize(x, 0.05) - x) <= 0.025 + 1e-9 * std::abs(x));
  });
  AcousticConfig c;
  Random rng(1);
  c.loss_probability = 1.0;
  REQUIRE_FALSE(Delivered(c, 10.0, &rng));
  c.loss_probability = 0.0;
  REQUIRE(Delivered(c, 10.0, &rng));
  c.burst_start = 100.0;
  c.burst_duration = 60.0;
  REQUIRE_FALSE(Delivered(c, 100.0, &rng));
  REQUIRE_FALSE(Delivered(c, 159.9, &rng));
  REQUIRE(Delivered(c, 160.0, &rng));
  c.loss_probability = 0.2;
  c.burst_duration = 0.0;
  int delivered = 0;
  for (int i = 0; i < 10000; ++i) delivered += Delivered(c, 0.0, &rng) ? 1 : 0;
  REQUIRE(std::abs(delivered / 10000.0 - 0.8) < 0.02);
  REQUIRE(SlotTime(c, 2, 1, 4) == Approx(11.25));
  AcousticConfig bad;
  bad.cycle = 0.0;
  REQUIRE_THROWS_WITH(ValidateAcousticConfig(bad), Catch::Contains("realism.acoustic.cycle = 0"));
  bad = AcousticConfig{};
  bad.processing_delay = 6.0;
  REQUIRE_THROWS_WITH(ValidateAcousticConfig(bad), Catch::Contains("shorter than the TDMA cycle"));
  bad = AcousticConfig{};
  bad.q_angle = -1.0;
  REQUIRE_THROWS_WITH(ValidateAcousticConfig(bad),
                      Catch::Contains("realism.acoustic.q_angle = -1"));
}

TEST_CASE("Sensors: the surge from RPM inverts the drag at steady state (Remark 6)", "[sensors]") {
  const MedusaParameters<double> m;
  rc::prop("SurgeFromThrust solves (-X_u - X_|u|u |u|) u = tau", [&] {
    const double u = *rc::gen::inRange(-3000000, 3000000) * 1e-6;
    const double tau = (-m.X_u - m.X_uu * std::abs(u)) * u;
    RC_ASSERT(std::abs(SurgeFromThrust(m, tau) - u) <= 1e-12 * (1.0 + std::abs(u)));
  });
  REQUIRE(SurgeFromThrust(m, 0.0) == 0.0);
  REQUIRE(SurgeFromThrust(m, std::nan("")) == 0.0);
}

TEST_CASE(
    "Sensors: USBL fixes grow noisier with range, outliers appear at their rate, ranges stay >= 0",
    "[sensors]") {
  SensorConfig c;
  Random rng(3);
  auto spread = [&](double range) {
    double sum2 = 0.0;
    for (int i = 0; i < 4000; ++i) {
      const RelativeFix f =
          MeasureUsbl(Vector2<double>(range, 0.0), rng.Normal(c.compass_sigma), c, &rng);
      sum2 += (f.rel_I - Vector2<double>(range, 0.0)).squaredNorm();
    }
    return std::sqrt(sum2 / 4000.0);
  };
  const double near = spread(5.0);
  const double far = spread(200.0);
  REQUIRE(far > 3.0 * near);
  // The nominal covariance matches the spread (no outliers).
  const RelativeFix f = MeasureUsbl(Vector2<double>(200.0, 0.0), 0.0, c, &rng);
  REQUIRE(std::sqrt(f.covariance.trace()) == Approx(far).epsilon(0.1));
  c.usbl_outlier_probability = 0.1;
  int outliers = 0;
  for (int i = 0; i < 5000; ++i)
    outliers += MeasureUsbl(Vector2<double>(10.0, 0.0), 0.0, c, &rng).outlier ? 1 : 0;
  REQUIRE(std::abs(outliers / 5000.0 - 0.1) < 0.015);
  for (int i = 0; i < 1000; ++i) REQUIRE(MeasureRange(0.01, c, &rng) >= 0.0);
  SensorConfig bad;
  bad.gps_rate = 0.0;
  REQUIRE_THROWS_WITH(ValidateSensorConfig(bad, "vehicles[0].sensors"),
                      Catch::Contains("vehicles[0].sensors.gps_rate = 0"));
  bad = SensorConfig{};
  bad.range_outlier_probability = 2.0;
  REQUIRE_THROWS_WITH(ValidateSensorConfig(bad, "s"),
                      Catch::Contains("s.range_outlier_probability = 2: must be a probability"));
  // The compass bias step switches on at its time.
  SensorConfig step;
  step.compass_sigma = 0.0;
  step.compass_bias_step = 0.1;
  step.compass_bias_time = 50.0;
  REQUIRE(MeasureCompass(0.2, 49.0, step, &rng) == Approx(0.2));
  REQUIRE(MeasureCompass(0.2, 50.0, step, &rng) == Approx(0.3));
}

}  // namespace
}  // namespace shoal
