#pragma once
/// @file
/// The one syntax of the `shoal` commands' option values (issue 17, part 9): a number is a finite
/// decimal (ParseNumber); a pair is `A,B` (`--k 0.5,1`, `--manoeuvre 0.05,0.01`) and a list
/// `A,B,...` (`--fault loss=0.1,0.2`, `--vehicle-bounds v1=0.1,0.02,0`) of such numbers (where an
/// item may be left out, `v1=0.1,,0`, an empty item is "not given"); an
/// assignment is `NAME=VALUE`; a size is `LxW` (`--footprint 1.0x0.45`); a seed is a decimal
/// integer in [0, 2^53] (the range of a scenario file's realism.seed, so every run can be replayed
/// from its file), and a choice is one of a listed set of words. Each refuses a bad value with a
/// ParameterError naming the option, the value and what is allowed.

#include <charconv>
#include <cmath>
#include <cstdint>
#include <system_error>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/common/validate.h"

namespace shoal::cli {

/// One finite decimal number: digits, sign, point, exponent (no spaces, no hex, no inf or nan,
/// none that over- or underflows), as in a YAML number. Else a ParameterError naming `option`, the
/// option's whole value `text` and `rule`.
inline double ParseNumber(const std::string& option, const std::string& text,
                          const std::string& part, const std::string& rule) {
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
}

/// "a,b,..." -> the numbers (ParseNumber each), `count` of them (0: one or more), split at `sep`.
/// `form` is how the option's help writes the value ("LO,HI", "U_TILDE,V,D_TILDE").
inline std::vector<double> ParseList(const std::string& option, const std::string& text,
                                     const std::string& part, const std::string& form,
                                     std::size_t count = 0, char sep = ',') {
  const std::string rule = "must be " + form + " (finite numbers separated by " +
                           (sep == ',' ? std::string("commas") : "'" + std::string(1, sep) + "'") +
                           ")";
  std::vector<double> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t at = part.find(sep, begin);
    out.push_back(ParseNumber(option, text, part.substr(begin, at - begin), rule));
    if (at == std::string::npos) break;
    begin = at + 1;
  }
  if (count > 0 && out.size() != count) ThrowParameterError(option, text, rule);
  return out;
}

/// As ParseList, with `count` items of which any may be empty ("0.1,,0"): an empty item is NaN,
/// "not given" (the option's own fallback applies).
inline std::vector<double> ParseListWithGaps(const std::string& option, const std::string& text,
                                             const std::string& part, const std::string& form,
                                             std::size_t count) {
  const std::string rule = "must be " + form + " (finite numbers or nothing, separated by commas)";
  std::vector<double> out;
  std::size_t begin = 0;
  while (true) {
    const std::size_t at = part.find(',', begin);
    const std::string item = part.substr(begin, at - begin);
    out.push_back(item.empty() ? std::numeric_limits<double>::quiet_NaN()
                               : ParseNumber(option, text, item, rule));
    if (at == std::string::npos) break;
    begin = at + 1;
  }
  if (out.size() != count) ThrowParameterError(option, text, rule);
  return out;
}

/// "a,b" -> {a, b}: two finite numbers separated by one comma. `form` is how the option's help
/// writes the pair ("LO,HI", "DV,DW").
inline std::pair<double, double> ParsePair(const std::string& option, const std::string& text,
                                           const std::string& form) {
  const std::string rule = "must be " + form + " (two finite numbers separated by a comma)";
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos)
    ThrowParameterError(option, text, rule);
  return {ParseNumber(option, text, text.substr(0, comma), rule),
          ParseNumber(option, text, text.substr(comma + 1), rule)};
}

/// "NAME=VALUE" -> {NAME, VALUE}, both non-empty; `form` as the help writes it.
inline std::pair<std::string, std::string> ParseAssignment(const std::string& option,
                                                           const std::string& text,
                                                           const std::string& form) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    ThrowParameterError(option, text, "must be " + form);
  return {text.substr(0, eq), text.substr(eq + 1)};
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
