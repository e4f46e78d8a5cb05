#pragma once
/// @file
/// SHA-256 (FIPS 180-4), for binding a certificate to the scenario it was made from.

#include <string>
#include <string_view>

namespace shoal::proofs {

/// The SHA-256 digest of `data` as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view data);

}  // namespace shoal::proofs
