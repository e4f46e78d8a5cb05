#pragma once
/// @file
/// Independent recheck of a stored certificate: every obligation and conclusion is recomputed
/// from the stored inputs alone and compared, bit for bit, with what the file claims.

#include <string>
#include <vector>

#include "proofs/certificate.h"

namespace shoal::proofs {

struct RecheckResult {
  bool ok{false};                       ///< the file's claims are exactly what the inputs give
  std::vector<std::string> mismatches;  ///< every claim that does not hold, by field
  Certificate recomputed;
};

/// @throws CertificateError for an unknown proposition or missing inputs.
RecheckResult RecheckCertificate(const Certificate& stored, const std::string& source);

/// Reads a certificate file's text and rechecks it: what every command that uses a certificate
/// (`simulate --certificate`, `report`) reads it with, so a forged file is refused before use.
/// @throws CertificateError for a malformed file (ParseCertificateJson) or one whose claims do
/// not recheck, naming the file and every claim that does not hold.
Certificate ReadRecheckedCertificate(const std::string& text, const std::string& source);

}  // namespace shoal::proofs
