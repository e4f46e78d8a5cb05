#pragma once
/// @file
/// Parameter validation helpers. Bad parameters are rejected where they enter, with a message
/// that names the field, the value and what is allowed (DESIGN.md, "Errors").

#include <cmath>
#include <stdexcept>
#include <string>
#include <string_view>

namespace shoal {

/// Thrown for any configuration or parameter that is out of its allowed range.
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Formats a double compactly and exactly: the shortest of %.6g .. %.17g that reads back as
/// `value` ("nan", "inf", "-inf" for the non-finite).
std::string FormatValue(double value);

/// Appends FormatValue(value) to `out` without a temporary string (the CSV writers).
void AppendValue(std::string& out, double value);

/// Throws ParameterError("<field> = <value>: <allowed>").
[[noreturn]] void ThrowParameterError(std::string_view field, std::string_view value,
                                      std::string_view allowed);

/// @throws ParameterError if `value` is NaN or infinite.
void RequireFinite(std::string_view field, double value);
/// @throws ParameterError unless `value` is finite and > 0.
void RequirePositive(std::string_view field, double value);
/// @throws ParameterError unless `value` is finite and >= 0.
void RequireNonNegative(std::string_view field, double value);

}  // namespace shoal
