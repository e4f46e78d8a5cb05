#include "core/common/validate.h"

#include <charconv>
#include <cstdint>
#include <cstring>

namespace shoal {

namespace {

// FormatValue into `buffer`; returns the end of the text.
char* FormatInto(double value, char (&buffer)[32]) {
  const auto copy = [&](const char* text) {
    const std::size_t n = std::strlen(text);
    std::memcpy(buffer, text, n);
    return buffer + n;
  };
  if (std::isnan(value)) return copy("nan");
  if (std::isinf(value)) return copy(value > 0 ? "inf" : "-inf");
  // The shortest of %.6g .. %.17g that reads back exactly. The shortest round trip has P
  // significant digits D (std::to_chars, scientific: "-d.ddde-XX"). %.pg is the closest p-digit
  // decimal, so it reads back for every p >= P, and for no p < P except where the rounding
  // interval is lopsided (x a power of two, whose lower neighbour is nearer) and the closest
  // P-digit decimal falls on its narrow side: the loop below then moves on to P + 1.
  // Otherwise the interval is symmetric, so the closest P-digit decimal lies in it and is D
  // (exact ties round to even in both), and for p > P it is D padded with zeros, which %g strips
  // again: %.pg, p = max(P, 6), is D in %g's layout (fixed when -4 <= X < p, X the exponent, else
  // d.ddde+XX), written here from D without a second conversion (issue 20).
  char shortest[32];
  const std::to_chars_result sci =
      std::to_chars(shortest, shortest + sizeof(shortest), value, std::chars_format::scientific);
  // Only a power of two (a zero significand field) has a lopsided interval. A subnormal (a zero
  // exponent field) has too few significant bits for D padded to be the closest p-digit decimal
  // (5e-324 is 4.94066e-324 at %.6g): both take printf's loop, on to_chars.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  const bool lopsided =
      (bits & ((std::uint64_t{1} << 52) - 1)) == 0 || (bits & (std::uint64_t{0x7ff} << 52)) == 0;
  const char* p = shortest;
  char* out = buffer;
  if (*p == '-') *out++ = *p++;
  char digits[20];
  int count = 0;
  for (; p != sci.ptr && *p != 'e'; ++p) {
    if (*p != '.') digits[count++] = *p;
  }
  int exponent = 0;
  std::from_chars(*(p + 1) == '+' ? p + 2 : p + 1, sci.ptr, exponent);
  if (lopsided) {  // or subnormal, or zero
    for (int precision = count > 6 ? count : 6;; ++precision) {
      const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                                   std::chars_format::general, precision);
      if (precision >= 17) return r.ptr;
      double back = 0.0;
      std::from_chars(buffer, r.ptr, back);
      if (back == value) return r.ptr;
    }
  }
  const int precision = count > 6 ? count : 6;
  if (exponent >= -4 && exponent < precision) {
    if (exponent < 0) {  // 0.000ddd
      *out++ = '0';
      *out++ = '.';
      for (int i = -1; i > exponent; --i) *out++ = '0';
      for (int i = 0; i < count; ++i) *out++ = digits[i];
    } else {  // ddd.ddd, or ddd000 when D is shorter than the integer part
      for (int i = 0; i <= exponent; ++i) *out++ = i < count ? digits[i] : '0';
      if (count > exponent + 1) {
        *out++ = '.';
        for (int i = exponent + 1; i < count; ++i) *out++ = digits[i];
      }
    }
    return out;
  }
  *out++ = digits[0];
  if (count > 1) {
    *out++ = '.';
    for (int i = 1; i < count; ++i) *out++ = digits[i];
  }
  *out++ = 'e';
  *out++ = exponent < 0 ? '-' : '+';
  const int magnitude = exponent < 0 ? -exponent : exponent;
  if (magnitude < 10) *out++ = '0';
  return std::to_chars(out, buffer + sizeof(buffer), magnitude).ptr;
}

}  // namespace

std::string FormatValue(double value) {
  char buffer[32];
  return {buffer, FormatInto(value, buffer)};
}

void AppendValue(std::string& out, double value) {
  char buffer[32];
  out.append(buffer, FormatInto(value, buffer));
}

void ThrowParameterError(std::string_view field, std::string_view value, std::string_view allowed) {
  std::string message(field);
  message += " = ";
  message += value;
  message += ": ";
  message += allowed;
  throw ParameterError(message);
}

void RequireFinite(std::string_view field, double value) {
  if (!std::isfinite(value)) ThrowParameterError(field, FormatValue(value), "must be finite");
}

void RequirePositive(std::string_view field, double value) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    ThrowParameterError(field, FormatValue(value), "must be finite and > 0");
  }
}

void RequireNonNegative(std::string_view field, double value) {
  if (!std::isfinite(value) || !(value >= 0.0)) {
    ThrowParameterError(field, FormatValue(value), "must be finite and >= 0");
  }
}

}  // namespace shoal
