#pragma once
// The independent checkers' results in tests (proofs/checker/checker.h): whether a finding
// mentions a text, and a double as the certificate files write it (a hex float).

#include <cstdio>
#include <string>

#include "proofs/checker/checker.h"

namespace shoal::testing {

/// Whether one of the result's findings contains `text`.
inline bool Mentions(const checker::CheckResult& r, const std::string& text) {
  for (const std::string& f : r.failures) {
    if (f.find(text) != std::string::npos) return true;
  }
  return false;
}

/// `v` as a hex float ("%a"), exactly as the files store numbers.
inline std::string Hex(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%a", v);
  return buffer;
}

}  // namespace shoal::testing
