#include "proofs/certificate.h"

#include <cfenv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace shoal::proofs {

namespace {

std::string Hex(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%a", v);
  return buffer;
}

// The decimal rendering written beside the exact hex values (informative, and checked).
std::string Decimal(const Bounds& b) {
  char lo[32], hi[32];
  std::snprintf(lo, sizeof(lo), "%.17g", b.lo);
  std::snprintf(hi, sizeof(hi), "%.17g", b.hi);
  return std::string("[") + lo + ", " + hi + "]";
}

nlohmann::json BoundsJson(const Bounds& b) {
  return {{"lo", Hex(b.lo)}, {"hi", Hex(b.hi)}, {"decimal", Decimal(b)}};
}

[[noreturn]] void Bad(const std::string& source, const std::string& field,
                      const std::string& what) {
  throw CertificateError(source + ": " + field + ": " + what);
}

double ParseHex(const nlohmann::json& j, const std::string& source, const std::string& field) {
  if (!j.is_string()) Bad(source, field, "must be a hex-float string such as \"0x1p-1\"");
  const std::string text = j.get<std::string>();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    Bad(source, field, "\"" + text + "\" is not a number");
  }
  // Exactly the double it names, written as shoal writes it: a literal with more than 53
  // significant bits (or a decimal) would round silently.
  if (Hex(v) != text) {
    Bad(source, field,
        "\"" + text + "\" is not the exact hex form of a double (it reads as " + Hex(v) + ")");
  }
  return v;
}

Bounds ParseBounds(const nlohmann::json& j, const std::string& source, const std::string& field) {
  if (!j.is_object() || !j.contains("lo") || !j.contains("hi")) {
    Bad(source, field, "must be an object with \"lo\" and \"hi\"");
  }
  Bounds b{ParseHex(j["lo"], source, field + ".lo"), ParseHex(j["hi"], source, field + ".hi")};
  if (!(b.lo <= b.hi)) Bad(source, field, "lo must be <= hi");
  if (j.contains("decimal") &&
      (!j["decimal"].is_string() || j["decimal"].get<std::string>() != Decimal(b))) {
    Bad(source, field + ".decimal", "does not match the exact values " + Decimal(b));
  }
  return b;
}

// "lo hi lo hi ...": `count` intervals of exact hex floats, each lo <= hi.
std::vector<Bounds> ParseHexIntervals(const nlohmann::json& j, std::size_t count,
                                      const std::string& source, const std::string& field) {
  if (!j.is_string()) Bad(source, field, "must be a string of hex floats \"lo hi ...\"");
  std::istringstream in(j.get<std::string>());
  std::vector<Bounds> out;
  std::string lo, hi;
  while (in >> lo) {
    if (!(in >> hi)) Bad(source, field, "has an odd number of values");
    Bounds b{ParseHex(nlohmann::json(lo), source, field),
             ParseHex(nlohmann::json(hi), source, field)};
    if (!(b.lo <= b.hi)) Bad(source, field, "lo must be <= hi");
    out.push_back(b);
  }
  if (out.size() != count) {
    Bad(source, field,
        "holds " + std::to_string(out.size()) + " intervals, not " + std::to_string(count));
  }
  return out;
}

std::string ParseString(const nlohmann::json& j, const char* key, const std::string& source,
                        const std::string& field) {
  if (!j.contains(key) || !j[key].is_string()) Bad(source, field + "." + key, "must be a string");
  return j[key].get<std::string>();
}

// An optional string field: "" when absent; a value of another type is an error naming the field.
std::string ParseOptionalString(const nlohmann::json& j, const char* key,
                                const std::string& source) {
  if (!j.contains(key)) return "";
  if (!j[key].is_string()) Bad(source, key, "must be a string");
  return j[key].get<std::string>();
}

Verdict ParseVerdict(const std::string& text, const std::string& source, const std::string& field) {
  for (Verdict v : {Verdict::kPassed, Verdict::kFailed, Verdict::kInconclusive}) {
    if (text == ToString(v)) return v;
  }
  Bad(source, field, "\"" + text + "\" is not passed, failed or inconclusive");
}

std::map<std::string, Bounds> ParseBoundsMap(const nlohmann::json& root, const char* key,
                                             const std::string& source) {
  if (!root.contains(key) || !root[key].is_object()) Bad(source, key, "must be an object");
  std::map<std::string, Bounds> out;
  for (const auto& [name, value] : root[key].items()) {
    out[name] = ParseBounds(value, source, std::string(key) + "." + name);
  }
  return out;
}

Cover ParseCover(const nlohmann::json& j, const std::string& source) {
  Cover c;
  if (!j.is_object()) Bad(source, "cover", "must be an object");
  c.obligation = ParseString(j, "obligation", source, "cover");
  if (!j.contains("dims") || !j["dims"].is_array() || j["dims"].empty())
    Bad(source, "cover.dims", "must be a list of names");
  for (const auto& d : j["dims"]) {
    if (!d.is_string()) Bad(source, "cover.dims", "must be a list of names");
    c.dims.push_back(d.get<std::string>());
  }
  const std::size_t n = c.dims.size();
  if (!j.contains("region") || !j["region"].is_array() || j["region"].size() != n) {
    Bad(source, "cover.region", "must hold one \"lo hi\" per dim");
  }
  for (std::size_t k = 0; k < n; ++k) {
    c.region.push_back(
        ParseHexIntervals(j["region"][k], 1, source, "cover.region[" + std::to_string(k) + "]")[0]);
  }
  if (!j.contains("leaves") || !j["leaves"].is_array() || j["leaves"].empty())
    Bad(source, "cover.leaves", "must be a non-empty list");
  for (std::size_t i = 0; i < j["leaves"].size(); ++i) {
    const std::string field = "cover.leaves[" + std::to_string(i) + "]";
    std::vector<Bounds> all = ParseHexIntervals(j["leaves"][i], n + 1, source, field);
    Cover::Leaf leaf{{all.begin(), all.begin() + static_cast<std::ptrdiff_t>(n)}, all.back()};
    if (!(leaf.enclosure.hi < 0.0))
      Bad(source, field,
          "a leaf's enclosure must lie below 0 (its upper end is " +
              FormatValue(leaf.enclosure.hi) + ")");
    c.leaves.push_back(std::move(leaf));
  }
  return c;
}

std::vector<SplitTree> ParseSplitTrees(const nlohmann::json& j, const std::string& source) {
  if (!j.is_array() || j.empty()) Bad(source, "split_trees", "must be a non-empty list");
  std::vector<SplitTree> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string field = "split_trees[" + std::to_string(i) + "]";
    const nlohmann::json& t = j[i];
    if (!t.is_object()) Bad(source, field, "must be an object");
    SplitTree tree;
    tree.obligation = ParseString(t, "obligation", source, field);
    if (!t.contains("dims") || !t["dims"].is_array() || t["dims"].empty())
      Bad(source, field + ".dims", "must be a list of names");
    for (const auto& d : t["dims"]) {
      if (!d.is_string()) Bad(source, field + ".dims", "must be a list of names");
      tree.dims.push_back(d.get<std::string>());
    }
    const std::size_t n = tree.dims.size();
    if (n > 10) Bad(source, field + ".dims", "must be at most 10 (one digit a split)");
    if (!t.contains("root") || !t["root"].is_array() || t["root"].size() != n)
      Bad(source, field + ".root", "must hold one \"lo hi\" per dim");
    for (std::size_t k = 0; k < n; ++k) {
      tree.root.push_back(ParseHexIntervals(t["root"][k], 1, source,
                                            field + ".root[" + std::to_string(k) + "]")[0]);
    }
    tree.codes = ParseString(t, "codes", source, field);
    for (std::size_t k = 0; k < tree.codes.size(); ++k) {
      const char c = tree.codes[k];
      if (!(c == 'L' || c == 'O' || (c >= '0' && c < static_cast<char>('0' + n)))) {
        Bad(source, field + ".codes",
            "character " + std::to_string(k) + " is '" + std::string(1, c) +
                "': allowed: L (decided), O (outside), 0.." + std::to_string(n - 1) + " (split)");
      }
    }
    out.push_back(std::move(tree));
  }
  return out;
}

}  // namespace

std::string ToString(const Bounds& b) {
  return "[" + FormatValue(b.lo) + ", " + FormatValue(b.hi) + "]";
}

Verdict DecideMargin(const Bounds& margin) {
  if (margin.lo > 0.0) return Verdict::kPassed;
  if (margin.hi <= 0.0) return Verdict::kFailed;
  return Verdict::kInconclusive;
}

const char* ToString(Verdict verdict) {
  switch (verdict) {
    case Verdict::kPassed:
      return "passed";
    case Verdict::kFailed:
      return "failed";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "?";
}

const char* ToString(Proposition proposition) {
  switch (proposition) {
    case Proposition::kProp42:
      return "4.2";
    case Proposition::kProp46:
      return "4.6";
    case Proposition::kObserver:
      return "5.27";
    case Proposition::kClosedLoop:
      return "closed-loop";
    case Proposition::kSampled:
      return "sampled";
    case Proposition::kSampledHeading:
      return "sampled-heading-surge";
  }
  return "?";
}

const Bounds& RequireConclusion(const Certificate& c, const std::string& key) {
  const auto it = c.conclusions.find(key);
  if (it == c.conclusions.end()) {
    throw CertificateError("conclusions." + key + ": missing from a passed Prop. " +
                           ToString(c.proposition) + " certificate");
  }
  return it->second;
}

Proposition ParseProposition(const std::string& text, const std::string& field) {
  for (Proposition p :
       {Proposition::kProp42, Proposition::kProp46, Proposition::kObserver,
        Proposition::kClosedLoop, Proposition::kSampled, Proposition::kSampledHeading}) {
    if (text == ToString(p)) return p;
  }
  throw CertificateError(field + ": \"" + text +
                         "\" is not one shoal certifies (4.2, 4.6, 5.27, closed-loop, sampled, "
                         "sampled-heading-surge)");
}

void RequireRoundToNearest(const std::string& who) {
  const int mode = std::fegetround();
  if (mode == FE_TONEAREST) return;
  const char* name = mode == FE_UPWARD       ? "upward"
                     : mode == FE_DOWNWARD   ? "downward"
                     : mode == FE_TOWARDZERO ? "toward zero"
                                             : "unknown";
  ThrowParameterError(
      who + ".rounding", name,
      "the certifier needs the FPU to round to nearest (fesetround(FE_TONEAREST)): its outward "
      "rounding is built on that mode");
}

const char* ToString(Source source) {
  switch (source) {
    case Source::kExogenous:
      return "exogenous";
    case Source::kProved:
      return "proved";
    case Source::kAssumed:
      return "assumed";
    case Source::kMeasured:
      return "measured";
    case Source::kChoice:
      return "choice";
  }
  return "?";
}

const char* ToString(Standing standing) {
  switch (standing) {
    case Standing::kNone:
      return "none";
    case Standing::kProved:
      return "proved";
    case Standing::kConditional:
      return "conditional";
  }
  return "?";
}

std::vector<std::string> Certificate::RestsOn() const {
  std::vector<std::string> out;
  for (const auto& [name, p] : provenance) {
    if (p.source == Source::kAssumed || p.source == Source::kMeasured)
      out.push_back(name + " (" + ToString(p.source) + ")");
  }
  // A hypothesis bound that says nowhere where it comes from is not proved either (a negative
  // bound is a proposition's "not given", e.g. Prop. 4.2's bound.w = -1).
  for (const auto& [name, b] : inputs) {
    if (name.rfind("bound.", 0) == 0 && b.hi >= 0.0 && !provenance.count(name))
      out.push_back(name + " (no provenance)");
  }
  return out;
}

Standing Certificate::standing() const {
  if (verdict() != Verdict::kPassed) return Standing::kNone;
  return RestsOn().empty() ? Standing::kProved : Standing::kConditional;
}

std::string DescribeVerdict(const Certificate& c) {
  std::string out = ToString(c.verdict());
  switch (c.standing()) {
    case Standing::kNone:
      break;
    case Standing::kProved:
      out += ", proved: every hypothesis exogenous or proved";
      break;
    case Standing::kConditional: {
      std::string rests;
      for (const std::string& r : c.RestsOn()) rests += (rests.empty() ? "" : ", ") + r;
      out += ", conditional: rests on " + rests;
      break;
    }
  }
  return out;
}

Verdict Certificate::verdict() const {
  bool all_passed = !obligations.empty();
  for (const Obligation& o : obligations) {
    if (o.verdict == Verdict::kFailed) return Verdict::kFailed;
    all_passed = all_passed && o.verdict == Verdict::kPassed;
  }
  return all_passed ? Verdict::kPassed : Verdict::kInconclusive;
}

std::string FormatCertificateJson(const Certificate& c) {
  nlohmann::ordered_json j;
  j["shoal_certificate"] = 1;
  j["proposition"] = ToString(c.proposition);
  j["title"] = c.title;
  j["verdict"] = ToString(c.verdict());
  j["standing"] = ToString(c.standing());
  j["rests_on"] = c.RestsOn();
  nlohmann::ordered_json inputs = nlohmann::ordered_json::object();
  for (const auto& [name, b] : c.inputs) inputs[name] = BoundsJson(b);
  j["inputs"] = inputs;
  nlohmann::ordered_json provenance = nlohmann::ordered_json::object();
  for (const auto& [name, p] : c.provenance)
    provenance[name] = {{"source", ToString(p.source)}, {"detail", p.detail}};
  j["provenance"] = provenance;
  j["evidence"] = c.evidence;
  j["obligations"] = nlohmann::ordered_json::array();
  for (const Obligation& o : c.obligations) {
    j["obligations"].push_back({{"name", o.name},
                                {"statement", o.statement},
                                {"enclosure", BoundsJson(o.enclosure)},
                                {"margin", BoundsJson(o.margin)},
                                {"verdict", ToString(o.verdict)},
                                {"detail", o.detail}});
  }
  nlohmann::ordered_json conclusions = nlohmann::ordered_json::object();
  for (const auto& [name, b] : c.conclusions) conclusions[name] = BoundsJson(b);
  j["conclusions"] = conclusions;
  j["scope"] = c.scope;
  if (!c.cover.empty()) {
    // One line per leaf: its box's lo hi per dim, then the enclosure's lo hi (hex floats).
    nlohmann::ordered_json cover;
    cover["obligation"] = c.cover.obligation;
    cover["dims"] = c.cover.dims;
    cover["region"] = nlohmann::ordered_json::array();
    for (const Bounds& b : c.cover.region) cover["region"].push_back(Hex(b.lo) + " " + Hex(b.hi));
    cover["leaves"] = nlohmann::ordered_json::array();
    for (const Cover::Leaf& leaf : c.cover.leaves) {
      std::string line;
      for (const Bounds& b : leaf.box) line += Hex(b.lo) + " " + Hex(b.hi) + " ";
      cover["leaves"].push_back(line + Hex(leaf.enclosure.lo) + " " + Hex(leaf.enclosure.hi));
    }
    j["cover"] = cover;
  }
  if (!c.trees.empty()) {
    j["split_trees"] = nlohmann::ordered_json::array();
    for (const SplitTree& t : c.trees) {
      nlohmann::ordered_json tree;
      tree["obligation"] = t.obligation;
      tree["dims"] = t.dims;
      tree["root"] = nlohmann::ordered_json::array();
      for (const Bounds& b : t.root) tree["root"].push_back(Hex(b.lo) + " " + Hex(b.hi));
      tree["codes"] = t.codes;
      j["split_trees"].push_back(tree);
    }
  }
  j["assumptions"] = c.assumptions;
  j["tool_version"] = c.tool_version;
  j["library_versions"] = c.library_versions;
  // No wall time: a certificate is the same bytes run to run (issue 21); `seconds` stays in
  // memory for the printed summary, and files of earlier versions that carry it still read.
  return j.dump(2) + "\n";
}

Certificate ParseCertificateJson(const std::string& text, const std::string& source) {
  constexpr std::size_t kMaxBytes = 16 << 20;
  if (text.size() > kMaxBytes) Bad(source, "(file)", "larger than 16 MiB; not a shoal certificate");
  nlohmann::json j;
  // A key twice in one object would be read as its last value: refused, like the scenario parser.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const nlohmann::json::parser_callback_t check_keys = [&](int, nlohmann::json::parse_event_t event,
                                                           nlohmann::json& parsed) {
    if (event == nlohmann::json::parse_event_t::object_start) keys.emplace_back();
    if (event == nlohmann::json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == nlohmann::json::parse_event_t::key && !keys.empty() && duplicate.empty() &&
        !keys.back().insert(parsed.get<std::string>()).second) {
      duplicate = parsed.get<std::string>();
    }
    return true;
  };
  try {
    j = nlohmann::json::parse(text, check_keys);
  } catch (const nlohmann::json::exception& e) {
    throw CertificateError(source + ": not valid JSON: " + e.what());
  }
  if (!duplicate.empty())
    Bad(source, "\"" + duplicate + "\"", "appears twice in one object; each key once");
  if (!j.is_object() || !j.contains("shoal_certificate") || j["shoal_certificate"] != 1) {
    Bad(source, "shoal_certificate", "missing or not 1: not a shoal certificate of this version");
  }
  Certificate c;
  c.proposition =
      ParseProposition(ParseString(j, "proposition", source, ""), source + ": proposition");
  c.title = ParseOptionalString(j, "title", source);
  c.inputs = ParseBoundsMap(j, "inputs", source);
  c.conclusions = ParseBoundsMap(j, "conclusions", source);
  if (!j.contains("obligations") || !j["obligations"].is_array())
    Bad(source, "obligations", "must be a list");
  for (std::size_t i = 0; i < j["obligations"].size(); ++i) {
    const nlohmann::json& o = j["obligations"][i];
    const std::string field = "obligations[" + std::to_string(i) + "]";
    if (!o.is_object()) Bad(source, field, "must be an object");
    Obligation ob;
    ob.name = ParseString(o, "name", source, field);
    ob.statement = ParseString(o, "statement", source, field);
    if (!o.contains("enclosure")) Bad(source, field + ".enclosure", "missing");
    if (!o.contains("margin")) Bad(source, field + ".margin", "missing");
    ob.enclosure = ParseBounds(o["enclosure"], source, field + ".enclosure");
    ob.margin = ParseBounds(o["margin"], source, field + ".margin");
    ob.verdict = ParseVerdict(ParseString(o, "verdict", source, field), source, field + ".verdict");
    if (o.contains("detail") && !o["detail"].is_string())
      Bad(source, field + ".detail", "must be a string");
    ob.detail = o.value("detail", "");
    // A passed obligation holds with room to spare: its margin's lower bound is > 0.
    if (ob.verdict == Verdict::kPassed && !(ob.margin.lo > 0.0)) {
      Bad(source, field + ".margin",
          "a passed obligation needs a margin whose lower bound is > 0, not " +
              FormatValue(ob.margin.lo));
    }
    c.obligations.push_back(ob);
  }
  if (j.contains("assumptions") && j["assumptions"].is_array()) {
    for (const auto& a : j["assumptions"])
      c.assumptions.push_back(a.is_string() ? a.get<std::string>() : a.dump());
  }
  if (j.contains("provenance")) {
    if (!j["provenance"].is_object()) Bad(source, "provenance", "must be an object");
    for (const auto& [k, v] : j["provenance"].items()) {
      const std::string field = "provenance." + k;
      if (!v.is_object()) Bad(source, field, "must be an object with \"source\" and \"detail\"");
      const std::string kind = ParseString(v, "source", source, field);
      Provenance p;
      bool known = false;
      for (Source s : {Source::kExogenous, Source::kProved, Source::kAssumed, Source::kMeasured,
                       Source::kChoice}) {
        if (kind == ToString(s)) {
          p.source = s;
          known = true;
        }
      }
      if (!known)
        Bad(source, field + ".source",
            "\"" + kind + "\": allowed: exogenous, proved, assumed, measured, choice");
      p.detail = ParseString(v, "detail", source, field);
      c.provenance[k] = p;
    }
  }
  if (j.contains("evidence")) {
    if (!j["evidence"].is_object()) Bad(source, "evidence", "must be an object of strings");
    for (const auto& [k, v] : j["evidence"].items()) {
      if (!v.is_string()) Bad(source, "evidence." + k, "must be a string");
      c.evidence[k] = v.get<std::string>();
    }
  }
  // The claims the file makes of itself must be the ones its obligations and provenance give.
  if (j.contains("verdict")) {
    const std::string stored = ParseString(j, "verdict", source, "");
    if (stored != ToString(c.verdict())) {
      Bad(source, "verdict",
          "\"" + stored + "\" but the obligations give \"" + ToString(c.verdict()) + "\"");
    }
  }
  if (j.contains("standing")) {
    const std::string stored = ParseString(j, "standing", source, "");
    if (stored != ToString(c.standing())) {
      Bad(source, "standing",
          "\"" + stored + "\" but the verdict and provenance give \"" + ToString(c.standing()) +
              "\"");
    }
  }
  if (j.contains("cover")) c.cover = ParseCover(j["cover"], source);
  if (j.contains("split_trees")) c.trees = ParseSplitTrees(j["split_trees"], source);
  c.scope = ParseOptionalString(j, "scope", source);
  if (!c.conclusions.empty() && c.scope.empty())
    Bad(source, "scope",
        "missing: a certificate with conclusions says for which trajectories they hold");
  c.tool_version = ParseOptionalString(j, "tool_version", source);
  c.library_versions = ParseOptionalString(j, "library_versions", source);
  if (j.contains("seconds") && !j["seconds"].is_number())
    Bad(source, "seconds", "must be a number");
  c.seconds = j.value("seconds", 0.0);
  return c;
}

}  // namespace shoal::proofs
