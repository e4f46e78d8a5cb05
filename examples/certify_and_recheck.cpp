// Certify a gain set (Prop. 4.2) from C++, write the certificate, read it back and recheck it:
// every obligation is recomputed from the stored inputs and compared bit for bit. A copy with a
// forged conclusion is refused. The same as `shoal certify` and `shoal recheck`.
#include <cstdio>
#include <string>

#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

int main() {
  using namespace shoal::proofs;
  Prop42Inputs in;  // the thesis's S1 gains, theta = 0.5
  in.u_tilde = 0.05;
  in.v = 0.02;
  Certificate cert = CertifyProp42(in);
  // Where each input bound comes from decides whether "passed" is proved or conditional.
  cert.provenance["bound.u_tilde"] = {Source::kAssumed, "the vehicle's design bound"};
  cert.provenance["bound.v"] = {Source::kAssumed, "the vehicle's design bound"};
  cert.provenance["bound.d_tilde"] = {Source::kExogenous, "0: d is known exactly"};
  std::printf("certified: %s, |e'| ultimately <= %.4f m, %zu leaves\n",
              DescribeVerdict(cert).c_str(), cert.conclusions.at("ultimate_bound_e_prime").hi,
              cert.cover.leaves.size());
  const std::string text = FormatCertificateJson(cert);

  const RecheckResult again =
      RecheckCertificate(ParseCertificateJson(text, "cert.json"), "cert.json");
  std::printf("recheck of the file: %s\n", again.ok ? "ok" : "MISMATCH");
  if (!again.ok) return 1;

  // A forged copy: the conclusion moved to 1e-3 m. Recheck recomputes it and says where.
  Certificate forged = ParseCertificateJson(text, "forged.json");
  forged.conclusions["ultimate_bound_e_prime"].hi = 1e-3;
  const RecheckResult caught = RecheckCertificate(forged, "forged.json");
  std::printf("recheck of a forged copy: %s\n", caught.ok ? "ACCEPTED (wrong)" : "refused");
  for (const std::string& m : caught.mismatches) std::printf("  %s\n", m.c_str());
  return caught.ok ? 1 : 0;
}
