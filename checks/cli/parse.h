#pragma once
/// @file
/// The one syntax of the `shoal` commands' option values (issue 17, part 9): a pair is `A,B`
/// (`--k 0.5,1`, `--manoeuvre 0.05,0.01`), a seed is a decimal integer in [0, 2^53] (the range
/// of a scenario file's realism.seed, so every run can be replayed from its file), and a choice
/// is one of a listed set of words. Each refuses a bad value with a ParameterError naming the
/// option, the value and what is allowed.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "core/common/validate.h"

namespace shoal::cli {

/// "a,b" -> {a, b}: two finite decimal numbers (digits, sign, point, exponent: no spaces, no hex,
/// no inf or nan, none that over- or underflows) separated by one comma. `form` is how the
/// option's help writes the pair ("LO,HI", "DV,DW").
inline std::pair<double, double> ParsePair(const std::string& option, const std::string& text,
                                           const std::string& form) {
  const std::string rule = "must be " + form + " (two finite numbers separated by a comma)";
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    ThrowParameterError(option, text, rule);
  auto number = [&](const std::string& part) {
    if (part.empty() || part.find_first_not_of("0123456789+-.eE") != std::string::npos)
      ThrowParameterError(option, text, rule);
    // from_chars takes no leading '+'; one is allowed here, as in a YAML number.
    const std::size_t skip = part.front() == '+' ? 1 : 0;
    if (skip == 1 && (part.size() == 1 || part[1] == '+' || part[1] == '-'))
      ThrowParameterError(option, text, rule);
    double x = 0.0;
    const char* first = part.data() + skip;
    const char* last = part.data() + part.size();
    const auto [end, error] = std::from_chars(first, last, x);
    if (error != std::errc() || end != last || !std::isfinite(x))
      ThrowParameterError(option, text, rule);
    return x;
  };
  return {number(text.substr(0, comma)), number(text.substr(comma + 1))};
}

/// The largest seed: a scenario file's realism.seed is in [0, 2^53].
inline constexpr std::uint64_t kMaxSeed = 1ULL << 53;

/// A seed option's text -> the seed: decimal digits only (no sign, no exponent), at most 2^53.
inline std::uint64_t ParseSeed(const std::string& option, const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 20 &&
                      text.find_first_not_of("0123456789") == std::string::npos;
  std::uint64_t value = 0;
  bool ok = digits;
  for (char c : text) {
    if (!ok) break;
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (value > (std::numeric_limits<std::uint64_t>::max() - d) / 10) ok = false;
    value = value * 10 + d;
  }
  if (!ok || value > kMaxSeed)
    ThrowParameterError(option, text, "must be a decimal integer in [0, 2^53]");
  return value;
}

/// One of `choices` by its word, or a ParameterError listing them.
template <typename Enum>
Enum ParseChoice(const std::string& option, const std::string& text,
                 const std::map<std::string, Enum>& choices) {
  const auto it = choices.find(text);
  if (it != choices.end()) return it->second;
  std::string list;
  for (const auto& [name, value] : choices) list += (list.empty() ? "" : ", ") + name;
  ThrowParameterError(option, text, "must be one of " + list);
}

}  // namespace shoal::cli
