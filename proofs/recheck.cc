#include "proofs/recheck.h"

#include "proofs/closed_loop.h"
#include "proofs/observer_cert.h"
#include "proofs/prop42.h"
#include "proofs/prop46.h"
#include "proofs/sampled_heading.h"

namespace shoal::proofs {

namespace {

void Compare(const Bounds& stored, const Bounds& fresh, const std::string& field,
             std::vector<std::string>* out) {
  if (!(stored == fresh))
    out->push_back(field + ": stored " + ToString(stored) + ", recomputed " + ToString(fresh));
}

}  // namespace

RecheckResult RecheckCertificate(const Certificate& stored, const std::string& source) {
  RecheckResult result;
  switch (stored.proposition) {
    case Proposition::kProp42:
      result.recomputed = CertifyProp42(Prop42InputsFromCertificate(stored, source));
      break;
    case Proposition::kProp46:
      result.recomputed = CertifyProp46(Prop46InputsFromCertificate(stored, source));
      break;
    case Proposition::kObserver:
      result.recomputed = CertifyObserver(ObserverCertInputsFromCertificate(stored, source));
      break;
    case Proposition::kClosedLoop:
    case Proposition::kSampled:
      result.recomputed = CertifyClosedLoop(ClosedLoopInputsFromCertificate(stored, source));
      break;
    case Proposition::kSampledHeading:
      result.recomputed =
          CertifySampledHeadingSurge(HeadingSampledInputsFromCertificate(stored, source));
      break;
  }
  const Certificate& fresh = result.recomputed;
  std::vector<std::string>& m = result.mismatches;
  // Inputs: the stored map must be exactly the one the inputs round-trip to (no extra keys).
  for (const auto& [name, b] : stored.inputs) {
    const auto it = fresh.inputs.find(name);
    if (it == fresh.inputs.end())
      m.push_back("inputs." + name + ": not an input of Prop. " + ToString(stored.proposition));
    else
      Compare(b, it->second, "inputs." + name, &m);
  }
  if (stored.obligations.size() != fresh.obligations.size()) {
    m.push_back("obligations: stored " + std::to_string(stored.obligations.size()) +
                ", recomputed " + std::to_string(fresh.obligations.size()));
  }
  for (std::size_t i = 0; i < std::min(stored.obligations.size(), fresh.obligations.size()); ++i) {
    const Obligation& s = stored.obligations[i];
    const Obligation& f = fresh.obligations[i];
    const std::string field = "obligations[" + std::to_string(i) + "] (" + f.name + ")";
    if (s.name != f.name) m.push_back(field + ".name: stored \"" + s.name + "\"");
    if (s.statement != f.statement) m.push_back(field + ".statement differs");
    Compare(s.enclosure, f.enclosure, field + ".enclosure", &m);
    Compare(s.margin, f.margin, field + ".margin", &m);
    if (s.verdict != f.verdict) {
      m.push_back(field + ".verdict: stored " + ToString(s.verdict) + ", recomputed " +
                  ToString(f.verdict));
    }
    if (s.detail != f.detail)
      m.push_back(field + ".detail: stored \"" + s.detail + "\", recomputed \"" + f.detail + "\"");
  }
  for (const auto& [name, b] : stored.conclusions) {
    const auto it = fresh.conclusions.find(name);
    if (it == fresh.conclusions.end())
      m.push_back("conclusions." + name + ": not a conclusion the inputs give");
    else
      Compare(b, it->second, "conclusions." + name, &m);
  }
  for (const auto& [name, b] : fresh.conclusions) {
    if (!stored.conclusions.count(name))
      m.push_back("conclusions." + name + ": missing from the file");
  }
  if (stored.assumptions != fresh.assumptions)
    m.push_back("assumptions differ from the proposition's");
  if (stored.scope != fresh.scope)
    m.push_back("scope: stored \"" + stored.scope + "\", recomputed \"" + fresh.scope + "\"");
  // The leaf cover is deterministic: it must be exactly the recomputed one.
  if (stored.cover.leaves.size() != fresh.cover.leaves.size()) {
    m.push_back("cover: stored " + std::to_string(stored.cover.leaves.size()) +
                " leaves, recomputed " + std::to_string(fresh.cover.leaves.size()));
  } else if (!(stored.cover == fresh.cover)) {
    std::size_t k = 0;
    while (k < stored.cover.leaves.size() && stored.cover.leaves[k] == fresh.cover.leaves[k]) ++k;
    m.push_back("cover differs from the recomputed one" +
                (k < stored.cover.leaves.size() ? " (first at leaves[" + std::to_string(k) + "])"
                                                : std::string(" (its header)")));
  }
  // The split trees likewise (the closed loop's bands).
  if (stored.trees.size() != fresh.trees.size()) {
    m.push_back("split_trees: stored " + std::to_string(stored.trees.size()) + ", recomputed " +
                std::to_string(fresh.trees.size()));
  } else {
    for (std::size_t k = 0; k < stored.trees.size(); ++k) {
      if (!(stored.trees[k] == fresh.trees[k]))
        m.push_back("split_trees[" + std::to_string(k) + "] (" + fresh.trees[k].obligation +
                    ") differs from the recomputed one");
    }
  }
  result.ok = m.empty();
  return result;
}

Certificate ReadRecheckedCertificate(const std::string& text, const std::string& source) {
  Certificate stored = ParseCertificateJson(text, source);
  const RecheckResult r = RecheckCertificate(stored, source);
  if (!r.ok) {
    std::string claims;
    for (const std::string& m : r.mismatches) claims += (claims.empty() ? "" : "; ") + m;
    throw CertificateError(source + ": rejected by recheck, " +
                           std::to_string(r.mismatches.size()) +
                           " claim(s) do not hold: " + claims);
  }
  return stored;
}

}  // namespace shoal::proofs
