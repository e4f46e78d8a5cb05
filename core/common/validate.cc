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
  // significant digits (std::to_chars, scientific). %.pg is the closest p-digit decimal, so it
  // reads back for every p >= P, and for no p < P except where the rounding interval is
  // lopsided (x a power of two, whose lower neighbour is nearer) and the closest P-digit decimal
  // falls on its narrow side: the check below then moves on to P + 1. to_chars in general format
  // with a precision writes the bytes of printf's %.pg. Two or three conversions and a
  // from_chars instead of up to twelve snprintf and strtod pairs (issue 20).
  const std::to_chars_result shortest =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific);
  int digits = 0;
  for (const char* p = buffer; p != shortest.ptr && *p != 'e'; ++p)
    digits += (*p >= '0' && *p <= '9') ? 1 : 0;
  // Only a power of two (a zero significand field) has a lopsided interval.
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  const bool lopsided = (bits & ((std::uint64_t{1} << 52) - 1)) == 0;
  for (int precision = digits > 6 ? digits : 6;; ++precision) {
    const std::to_chars_result out = std::to_chars(buffer, buffer + sizeof(buffer), value,
                                                   std::chars_format::general, precision);
    if (!lopsided || precision >= 17) return out.ptr;
    double back = 0.0;
    std::from_chars(buffer, out.ptr, back);
    if (back == value) return out.ptr;
  }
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
