// libFuzzer harness: any bytes as a certificate file, parsed and, when it parses, rechecked.
// A CertificateError (or ParameterError, its base, from an invalid stored input) is the only
// allowed failure. Recheck reruns the proof's branch and bound, so files that ask for more
// than kMaxBoxes boxes are parsed but not rechecked (the search budget is an input, capped at
// 1e8 by the reader; a fuzzer that raised it would only measure time).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/common/validate.h"
#include "proofs/certificate.h"
#include "proofs/recheck.h"

namespace {

constexpr double kMaxBoxes = 2000;

bool CheapToRecheck(const shoal::proofs::Certificate& c) {
  for (const auto& [name, bounds] : c.inputs) {
    if (name.find("max_boxes") != std::string::npos && !(bounds.hi <= kMaxBoxes)) return false;
  }
  return c.proposition !=
         shoal::proofs::Proposition::kProp46;  // its recheck samples a grid: seconds per file
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const shoal::proofs::Certificate c = shoal::proofs::ParseCertificateJson(text, "fuzz.json");
    shoal::proofs::FormatCertificateJson(c);
    if (CheapToRecheck(c)) shoal::proofs::RecheckCertificate(c, "fuzz.json");
  } catch (const shoal::ParameterError&) {}
  return 0;
}
