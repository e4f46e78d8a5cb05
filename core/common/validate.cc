#include "core/common/validate.h"

#include <cstdio>

namespace shoal {

std::string FormatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  // Shortest of %.6g .. %.17g that reads back exactly.
  char buffer[32];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

void ThrowParameterError(std::string_view field, std::string_view value,
                         std::string_view allowed) {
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
