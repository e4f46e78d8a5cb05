// libFuzzer harness: the certificate reader against the recheck path. The input is a list of
// edits (10 bytes each: what, which, and a value or a nudge in ulps) applied to the numbers of a
// valid certificate (Prop. 4.2 at S1's gains, made in the process); the edited
// certificate is written with FormatCertificateJson, read back with ParseCertificateJson and
// rechecked. Allowed: a CertificateError (or ParameterError) from the reader or the recheck.
// The oracle: an edit of a claim (a conclusion, an obligation's enclosure, margin or verdict, a
// leaf of the cover) with the inputs unchanged is never accepted, and what the writer writes the
// reader reads back equal.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <string>

#include "core/common/validate.h"
#include "proofs/certificate.h"
#include "proofs/prop42.h"
#include "proofs/recheck.h"

namespace {

using shoal::proofs::Bounds;
using shoal::proofs::Certificate;

// Prop. 4.2 at S1's gains with S1's measured bounds (assumed here), certified once in this
// process: always the current file format.
const Certificate& Base() {
  static const Certificate base = [] {
    shoal::proofs::Prop42Inputs in;
    in.u_tilde = 0.17941644256885414;
    in.v = 0.03;
    Certificate c = shoal::proofs::CertifyProp42(in);
    for (const char* key : {"bound.u_tilde", "bound.v", "bound.d_tilde"}) {
      c.provenance[key] = {shoal::proofs::Source::kAssumed, "fuzz_recheck"};
    }
    return c;
  }();
  return base;
}

// The edit's new value for `old`: the raw double, or (when its top byte is odd) old nudged by
// a signed number of ulps from its low byte.
double NewValue(double old, const std::uint8_t* bytes) {
  double raw = 0.0;
  std::memcpy(&raw, bytes, sizeof raw);
  if ((bytes[7] & 1U) == 0) return raw;
  const int ulps =
      bytes[0] < 128 ? static_cast<int>(bytes[0]) : static_cast<int>(bytes[0]) - 256;  // signed
  double v = old;
  for (int i = 0; i < std::abs(ulps); ++i) v = std::nextafter(v, ulps > 0 ? INFINITY : -INFINITY);
  return v;
}

template <typename Map>
Bounds* Nth(Map* map, std::size_t n) {
  if (map->empty()) return nullptr;
  auto it = map->begin();
  std::advance(it, static_cast<std::ptrdiff_t>(n % map->size()));
  return &it->second;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Certificate c = Base();
  constexpr std::size_t kRecord = 10;
  for (std::size_t at = 0; at + kRecord <= size && at < 16 * kRecord; at += kRecord) {
    const std::uint8_t what = data[at] % 7;
    const std::size_t which = data[at + 1];
    const std::uint8_t* value = data + at + 2;
    double* target = nullptr;
    switch (what) {
      case 0:
      case 1:
        if (Bounds* b = Nth(&c.conclusions, which)) target = what == 0 ? &b->lo : &b->hi;
        break;
      case 2: {
        shoal::proofs::Obligation& o = c.obligations[which % c.obligations.size()];
        target = (value[1] & 1U) != 0 ? &o.margin.lo : &o.enclosure.hi;
        break;
      }
      case 3: {
        shoal::proofs::Obligation& o = c.obligations[which % c.obligations.size()];
        o.verdict = static_cast<shoal::proofs::Verdict>(value[0] % 3);
        break;
      }
      case 4:
      case 5:
        if (Bounds* b = Nth(&c.inputs, which)) target = what == 4 ? &b->lo : &b->hi;
        break;
      default:
        if (!c.cover.leaves.empty()) {
          auto& leaf = c.cover.leaves[(which * 131 + value[2]) % c.cover.leaves.size()];
          target =
              (value[1] & 1U) != 0 ? &leaf.enclosure.hi : &leaf.box[value[3] % leaf.box.size()].lo;
        }
        break;
    }
    if (target == nullptr) continue;
    *target = NewValue(*target, value);
  }
  // Decided on the result, not on the edits (two edits can cancel); -0 for 0 is no edit.
  const Certificate& base = Base();
  const bool claim_edited = c.conclusions != base.conclusions ||
                            c.obligations != base.obligations || !(c.cover == base.cover);
  const bool input_edited = c.inputs != base.inputs;
  std::string text;
  Certificate read;
  try {
    text = shoal::proofs::FormatCertificateJson(c);
    read = shoal::proofs::ParseCertificateJson(text, "edited.json");
  } catch (const shoal::ParameterError&) {
    return 0;  // e.g. a NaN or lo > hi: refused by the reader, named
  }
  // What the reader accepts, the writer writes back the same.
  if (shoal::proofs::FormatCertificateJson(read) != text) __builtin_trap();
  try {
    const shoal::proofs::RecheckResult r = shoal::proofs::RecheckCertificate(read, "edited.json");
    if (r.ok && claim_edited && !input_edited) __builtin_trap();  // a forged claim accepted
  } catch (const shoal::ParameterError&) {}
  return 0;
}
