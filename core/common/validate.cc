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
  // significant digits D and exponent X (std::to_chars, scientific: "-d.ddde-XX"); no p < P reads
  // back. For a normal double that is not a power of two the rounding interval is symmetric, so
  // the closest P-digit decimal, which is %.Pg, lies in it and is D (exact ties round half to even
  // in both); and for P < 6, %.6g is D padded with zeros (the gap between doubles is far below
  // half a 6-digit step), which %g strips again. So %.pg, p = max(P, 6), is D in %g's layout:
  // fixed when -4 <= X < p, else d.ddde+XX, written here from D without a second conversion
  // (issue 20). A power of two (a lopsided interval: %.Pg can fall on its narrow side and not
  // read back), a subnormal (too few bits: 5e-324 is 4.94066e-324 at %.6g) and zero take printf's
  // loop instead, on to_chars.
  char shortest[32];
  const std::to_chars_result sci =
      std::to_chars(shortest, shortest + sizeof(shortest), value, std::chars_format::scientific);
  // A zero significand field (a power of two; also 2^-1022, whose neighbours are in fact evenly
  // spaced) or a zero exponent field (a subnormal, or zero).
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  const bool use_loop =
      (bits & ((std::uint64_t{1} << 52) - 1)) == 0 || (bits & (std::uint64_t{0x7ff} << 52)) == 0;
  const char* p = shortest;
  char* out = buffer;
  if (*p == '-') *out++ = *p++;
  char digits[20] = {};  // to_chars writes at least one digit; initialised for the analyser
  int count = 0;
  for (; p != sci.ptr && *p != 'e'; ++p) {
    if (*p != '.') digits[count++] = *p;
  }
  int exponent = 0;
  std::from_chars(*(p + 1) == '+' ? p + 2 : p + 1, sci.ptr, exponent);
  if (use_loop) {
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
