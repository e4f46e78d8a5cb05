#pragma once
// Tampering with certificate files: the positions of every digit of the stored numbers, and
// whether `recheck` rejects an edited file.

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string>
#include <vector>

#include <rapidcheck.h>

#include "proofs/recheck.h"

namespace shoal::testing {

/// Every hex digit inside the "lo", "hi" and "decimal" strings of a certificate's JSON: the
/// inputs, enclosures, margins and conclusions.
inline std::vector<std::size_t> CertificateDigitPositions(const std::string& text) {
  std::vector<std::size_t> positions;
  for (const char* key : {"\"lo\": \"", "\"hi\": \"", "\"decimal\": \""}) {
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      const std::size_t begin = at + std::strlen(key);
      for (std::size_t k = begin; k < text.size() && text[k] != '"'; ++k) {
        if (std::isxdigit(static_cast<unsigned char>(text[k]))) positions.push_back(k);
      }
    }
  }
  return positions;
}

/// text with the digit at k changed (1 -> 2, anything else -> 1).
inline std::string FlipDigit(std::string text, std::size_t k) {
  text[k] = text[k] == '1' ? '2' : '1';
  return text;
}

/// Whether an edit changes what the file says. Changing the exponent digit of a zero
/// ("0x0p+0" -> "0x0p+1") does not: the stored value is still 0, and that edit is no edit.
inline bool ChangesTheFile(const std::string& text, const std::string& edited) {
  try {
    return proofs::FormatCertificateJson(proofs::ParseCertificateJson(edited, "e.json")) !=
           proofs::FormatCertificateJson(proofs::ParseCertificateJson(text, "t.json"));
  } catch (const proofs::CertificateError&) {
    return true;
  }
}

/// Whether parsing and rechecking rejects the file: a mismatch, a malformed file, or an input
/// that is itself invalid (say lo > hi).
inline bool RecheckRejects(const std::string& text) {
  try {
    return !proofs::RecheckCertificate(proofs::ParseCertificateJson(text, "t.json"), "t.json").ok;
  } catch (const proofs::CertificateError&) {
    return true;
  } catch (const ParameterError&) {
    return true;
  }
}

/// The tampering property, inside rc::prop: flipping a digit at a random position of `positions`
/// (CertificateDigitPositions) that changes a stored value makes recheck (or parsing) fail.
inline void CheckTamperingIsDetected(const std::string& text,
                                     const std::vector<std::size_t>& positions) {
  const std::string edited = FlipDigit(text, *rc::gen::elementOf(positions));
  RC_PRE(ChangesTheFile(text, edited));
  RC_ASSERT(RecheckRejects(edited));
}

/// Recheck of a certificate's text: empty when every claim rechecks, else the first mismatch.
inline std::string RecheckText(const std::string& text) {
  const proofs::RecheckResult r =
      proofs::RecheckCertificate(proofs::ParseCertificateJson(text, "c.json"), "c.json");
  if (r.ok) return "";
  return r.mismatches.empty() ? std::string("recheck failed") : r.mismatches.front();
}

/// About `samples` digits spread evenly over the file's numbers, each flipped in turn: how many
/// of the edits changed the file, and how many of those recheck accepted (it must accept none).
struct TamperOutcome {
  int changed{0};
  int accepted{0};
};
inline TamperOutcome TamperSpreadDigits(const std::string& text, std::size_t samples = 25) {
  TamperOutcome out;
  const std::vector<std::size_t> digits = CertificateDigitPositions(text);
  const std::size_t stride = std::max<std::size_t>(1, digits.size() / samples);
  for (std::size_t k = 0; k < digits.size(); k += stride) {
    const std::string edited = FlipDigit(text, digits[k]);
    if (!ChangesTheFile(text, edited)) continue;
    ++out.changed;
    if (!RecheckRejects(edited)) ++out.accepted;
  }
  return out;
}

}  // namespace shoal::testing
