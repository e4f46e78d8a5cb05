#pragma once
/// @file
/// The one syntax of the `shoal` commands' option values (issue 17, part 9): a pair is `A,B`
/// (`--k 0.5,1`, `--manoeuvre 0.05,0.01`), a seed is a decimal integer in [0, 2^53] (the range
/// of a scenario file's realism.seed, so every run can be replayed from its file), and a choice
/// is one of a listed set of words. Each refuses a bad value with a ParameterError naming the
/// option, the value and what is allowed.

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "core/common/validate.h"

namespace shoal::cli {

/// "a,b" -> {a, b}: two numbers (std::stod, the whole part each) separated by one comma.
/// `form` is how the option's help writes the pair ("LO,HI", "DV,DW").
inline std::pair<double, double> ParsePair(const std::string& option, const std::string& text,
                                           const std::string& form) {
  const std::string rule = "must be " + form + " (two numbers separated by a comma)";
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    ThrowParameterError(option, text, rule);
  auto number = [&](const std::string& part) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != part.size()) ThrowParameterError(option, text, rule);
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
