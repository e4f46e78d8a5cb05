// FormatValue (core/common/validate.h), the number format of every CSV, message and table: the
// shortest of %.6g .. %.17g that reads back exactly. Since issue 20 it is written from one
// std::to_chars conversion (printf's loop on to_chars for powers of two and subnormals); these
// tests hold it to the bytes of the printf loop it replaced, on special values, on every binade,
// at exact ties, at the layout's boundaries, on subnormals and on random bit patterns, and check
// the round trip.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include <catch2/catch.hpp>
#include <rapidcheck/catch.h>

#include "core/common/validate.h"

namespace shoal {
namespace {

// The definition before issue 20, kept as the reference.
std::string PrintfShortest(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

double FromBits(std::uint64_t bits) {
  double x = 0.0;
  std::memcpy(&x, &bits, sizeof(x));
  return x;
}

TEST_CASE("FormatValue writes the bytes of the printf loop on special values", "[common][format]") {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (const double x : {0.0,
                         -0.0,
                         1.0,
                         -1.0,
                         0.1,
                         0.5,
                         1e-4,
                         1e-5,
                         0.0001234,
                         123456.0,
                         1234567.0,
                         1e15,
                         1e16,
                         1e17,
                         1e21,
                         1e22,
                         1e300,
                         5e-324,
                         -5e-324,
                         2.2250738585072014e-308,
                         1.7976931348623157e308,
                         0.30000000000000004,
                         1.0 / 3.0,
                         2.0 / 3.0,
                         100.0,
                         1e6,
                         999999.5,
                         9999995.0,
                         0.02,
                         -0.02,
                         3.141592653589793}) {
    INFO(x);
    REQUIRE(FormatValue(x) == PrintfShortest(x));
  }
  REQUIRE(FormatValue(kInf) == "inf");
  REQUIRE(FormatValue(-kInf) == "-inf");
  REQUIRE(FormatValue(std::nan("")) == "nan");
}

TEST_CASE("FormatValue writes the bytes of the printf loop on every binade", "[common][format]") {
  // Powers of two and their neighbours, and the decimal-looking values k / 10^j near each.
  for (int e = -1074; e <= 1023; ++e) {
    const double x = std::ldexp(1.0, e);
    for (const double y :
         {x, std::nextafter(x, 0.0), std::nextafter(x, INFINITY), -x, 3.0 * x, 0.7 * x}) {
      if (!std::isfinite(y)) continue;
      INFO(y);
      REQUIRE(FormatValue(y) == PrintfShortest(y));
    }
  }
}

TEST_CASE(
    "FormatValue writes the bytes of the printf loop at exact ties and at the layout's boundaries",
    "[common][format]") {
  // Doubles whose exact decimal ends in 5 one digit past their shortest length: k + 1/4 and
  // k + 3/4 near 1.5e15 have two 17-digit neighbours at the same distance, both in the rounding
  // interval (printf and to_chars both round half to even), and k + j/8 near 6e14.
  for (double base : {1.2e15, 1.5e15, 2.0e15, 2.2e15}) {
    for (int k = 0; k < 200; ++k) {
      for (double frac : {0.25, 0.75}) {
        const double x = std::floor(base) + k + frac;
        INFO(x);
        REQUIRE(FormatValue(x) == PrintfShortest(x));
        REQUIRE(FormatValue(-x) == PrintfShortest(-x));
      }
    }
  }
  // n + odd / 2^k across the scales where such ties occur (6e14 + 0.25 is a 16-digit tie, 1.5e14 +
  // odd / 8 a 17-digit one, 8 + 2^-16 = 8.0000152587890625 a 16-digit one, 8.000015258789062).
  REQUIRE(FormatValue(8.0 + std::ldexp(1.0, -16)) == "8.000015258789062");
  for (int e = -2; e <= 52; ++e) {
    for (int k = 1; k <= 60; ++k) {
      for (int j : {1, 3, 5, 7}) {
        const double x = std::ldexp(1.0, e) + k + j * std::ldexp(1.0, -(e > 40 ? 3 : 18 - e / 3));
        INFO(x);
        REQUIRE(FormatValue(x) == PrintfShortest(x));
      }
    }
  }
  for (int k = 0; k < 400; ++k) {
    for (const double x : {6e14 + k + 0.25, 6e14 + k + 0.75, 1.5e14 + k + 0.125 * (2 * (k % 4) + 1),
                           8.0 + (2 * k + 1) * std::ldexp(1.0, -16)}) {
      INFO(x);
      REQUIRE(FormatValue(x) == PrintfShortest(x));
    }
  }
  // Around the switches between fixed and scientific (exponents -5/-4 and P/P - 1) and the
  // integers %g writes with trailing zeros.
  for (int e = -7; e <= 18; ++e) {
    for (double m : {1.0, 1.5, 9.99999, 9.999995, 1.234567890123, 9.9999999999999991}) {
      const double x = m * std::pow(10.0, e);
      for (const double y : {x, std::nextafter(x, 0.0), std::nextafter(x, INFINITY)}) {
        INFO(y);
        REQUIRE(FormatValue(y) == PrintfShortest(y));
      }
    }
  }
  // Subnormals, whose few significant bits make %.6g longer than the shortest round trip.
  for (std::uint64_t bits = 1; bits < 4000; bits += 7) {
    const double x = FromBits(bits);
    INFO(x);
    REQUIRE(FormatValue(x) == PrintfShortest(x));
  }
}

TEST_CASE(
    "FormatValue writes the bytes of the printf loop and reads back exactly on random doubles",
    "[common][format]") {
  rc::prop("random bit patterns", [] {
    const double x = FromBits(*rc::gen::arbitrary<std::uint64_t>());
    const std::string s = FormatValue(x);
    RC_ASSERT(s == PrintfShortest(x));
    if (std::isfinite(x)) RC_ASSERT(std::strtod(s.c_str(), nullptr) == x);
  });
  rc::prop("values of the size a simulation writes", [] {
    const double x =
        *rc::gen::inRange(-100000000, 100000000) * std::pow(10.0, *rc::gen::inRange(-12, 4));
    RC_ASSERT(FormatValue(x) == PrintfShortest(x));
  });
}

}  // namespace
}  // namespace shoal
