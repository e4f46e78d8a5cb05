// Versions of the libraries behind the proofs, for certificates. Arb stays private to proofs/.
#include <arb.h>

#include <string>

#include "proofs/certificate.h"

namespace shoal::proofs {

std::string IntervalLibraryVersion() {
  return "Arb " + std::to_string(__ARB_VERSION) + "." + std::to_string(__ARB_VERSION_MINOR) + "." +
         std::to_string(__ARB_VERSION_PATCHLEVEL) + ", FLINT " + FLINT_VERSION;
}

}  // namespace shoal::proofs
