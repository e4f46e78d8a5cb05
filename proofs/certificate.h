#pragma once
/// @file
/// Certificates: the inputs a proposition was checked for, every obligation with its
/// enclosure, margin and verdict, the conclusions with enclosed numbers, and the assumptions.
/// Written to JSON with every number exact (C99 hex floats), so `shoal recheck` can recompute
/// each obligation from the stored inputs and compare bit for bit.

#include <map>
#include <string>
#include <vector>

#include "core/common/validate.h"

namespace shoal::proofs {

/// A malformed or inconsistent certificate file: names the file and the field.
class CertificateError : public ParameterError {
 public:
  using ParameterError::ParameterError;
};

/// A closed interval of doubles as stored in a certificate.
struct Bounds {
  double lo{0.0};
  double hi{0.0};
  bool operator==(const Bounds&) const = default;
};

enum class Verdict { kPassed, kFailed, kInconclusive };
const char* ToString(Verdict verdict);

/// The propositions shoal certifies. The strings ("4.2", "4.6", "5.27") are their form in files
/// and on the command line only.
enum class Proposition {
  kProp42,      ///< Props. 4.1/4.2: outer-loop ISS (proofs/prop42.h)
  kProp46,      ///< Prop. 4.6: closed-loop invariant set (proofs/prop46.h)
  kObserver,    ///< (5.24)-(5.27): an observer's ISS bound (proofs/observer_cert.h)
  kClosedLoop,  ///< the closed loop on its mission, end to end (proofs/closed_loop.h, issue 15)
  kSampled,  ///< the same with (4.11) sampled and held (proofs/closed_loop.h, period > 0; issue 16)
  kSampledHeading,  ///< the heading/surge law (6.2)-(6.5) with its PID, sampled and held
                    ///< (proofs/sampled_heading.h)
};
/// "4.2", "4.6", "5.27", "closed-loop", "sampled", "sampled-heading-surge".
const char* ToString(Proposition proposition);
/// The proposition of `text` ("4.2", "4.6", "5.27"). @throws CertificateError naming `field` and
/// the value otherwise.
Proposition ParseProposition(const std::string& text, const std::string& field);

/// One named obligation of a proposition.
struct Obligation {
  std::string name;       ///< e.g. "input_restriction_4_16"
  std::string statement;  ///< what is claimed, in words and symbols
  Bounds enclosure;       ///< the enclosed quantity
  Bounds margin;          ///< how far from failing (> 0 means it holds); its lower bound decides
  Verdict verdict{Verdict::kInconclusive};
  std::string detail;  ///< why it failed or was inconclusive; how it was discharged
  bool operator==(const Obligation&) const = default;
};

/// Where a certificate's hypothesis comes from (docs/what-is-proved.md).
enum class Source {
  kExogenous,  ///< a bound on an input from outside the loop (the scenario, the mission, a given
               ///< d~), or a fact by construction
  kProved,     ///< proved by another certificate (the detail names it)
  kAssumed,    ///< a bound on a state of the loop given by the user (which option)
  kMeasured,   ///< measured on a simulation (which run and window): an observation
  kChoice,     ///< a parameter of the claim itself (a level set's level), not a hypothesis
};
const char* ToString(Source source);

struct Provenance {
  Source source{Source::kExogenous};
  std::string detail;
  bool operator==(const Provenance&) const = default;
};

/// What a passed certificate's claim stands on: proved when every hypothesis is exogenous,
/// proved or a choice; conditional when some is assumed or measured, or is an input "bound.*"
/// with no provenance (a library caller's bound says nothing of where it comes from). kNone
/// unless passed.
enum class Standing { kNone, kProved, kConditional };
const char* ToString(Standing standing);

/// The leaves of a branch and bound that passed: boxes over `dims` whose union covers `region`,
/// each with the certifier's enclosure of the obligation's function on it (hi < 0). What the
/// independent checker (proofs/checker/checker.h) re-evaluates with another interval library.
struct Cover {
  struct Leaf {
    std::vector<Bounds> box;  ///< one interval per dim
    Bounds enclosure;         ///< the certifier's enclosure of the function on the box
    bool operator==(const Leaf&) const = default;
  };
  std::string obligation;  ///< the obligation it discharges ("lyapunov_decrease_bnb")
  std::vector<std::string>
      dims;  ///< "r", "phi" (polar e'), then for gain boxes "k11", "k12", "k22", "n"
  std::vector<Bounds> region;  ///< the box the leaves must cover, one interval per dim
  std::vector<Leaf> leaves;
  [[nodiscard]] bool empty() const { return leaves.empty(); }
  bool operator==(const Cover&) const = default;
};

/// The split tree of a passed band search (the closed loop's `mode[m].band[j].decrease_bnb`), for
/// the independent checker (proofs/checker/checker.h, CheckClosedLoopCertificate): the search
/// (SearchNegative, proofs/branch_and_bound.h) starts from `root` and takes boxes depth first,
/// the lower half of a split first; `codes` has one character per box taken, in that order: '0' +
/// d when it was bisected at its midpoint along dimension d, 'L' when the obligation was decided
/// on it, 'O' when it lies outside the band. The tree is a hint for the checker, which re-proves
/// every box itself; what it must cover is the band, which it derives from the mode's U and
/// levels.
struct SplitTree {
  std::string obligation;         ///< the obligation it discharges
  std::vector<std::string> dims;  ///< "z_0", ..., "z_4", "r"
  std::vector<Bounds> root;       ///< one interval per dim
  std::string codes;
  bool operator==(const SplitTree&) const = default;
};

struct Certificate {
  Proposition proposition{Proposition::kProp42};
  std::string title;
  std::map<std::string, Bounds> inputs;  ///< every input, an interval (a point is lo = hi)
  std::vector<Obligation> obligations;
  std::map<std::string, Bounds> conclusions;  ///< e.g. the ultimate bound on |e'|
  /// For which trajectories and times the conclusions hold ("for |e'(t0)| <= 100 m while the
  /// input bounds hold: ..."); set by the certifier whenever it concludes something.
  std::string scope;
  std::vector<std::string> assumptions;
  std::map<std::string, Provenance> provenance;  ///< where each input bound comes from
  /// What the certificate was made from, for `shoal recheck --scenario`: "scenario" (its name),
  /// "scenario_sha256" (SHA-256 of the canonical YAML, io::EmitScenarioYaml), "vehicle". Empty
  /// for a certificate made from inputs alone.
  std::map<std::string, std::string> evidence;
  /// The passed branch and bound's leaves (Prop. 4.2), for the independent checker; empty
  /// otherwise.
  Cover cover;
  /// The passed band searches' split trees (the continuous closed loop), for the independent
  /// checker; empty otherwise.
  std::vector<SplitTree> trees;
  std::string tool_version;
  std::string library_versions;
  /// Wall time of the search that made it; printed, not written (files are the same bytes run
  /// to run), read back as 0 unless an older file carries it.
  double seconds{0.0};
  /// Passed when every obligation passed; failed when any failed; else inconclusive.
  Verdict verdict() const;
  /// From verdict() and the provenance (Standing).
  Standing standing() const;
  /// The hypotheses a passed claim rests on that are not proved: "bound.v (measured)", ...
  std::vector<std::string> RestsOn() const;
};

/// The conclusion `key` of a passed certificate, for the typed readers (Prop42ConclusionsOf, ...).
/// @throws CertificateError "conclusions.<key>: missing from a passed Prop. <id> certificate".
const Bounds& RequireConclusion(const Certificate& certificate, const std::string& key);

/// "[lo, hi]", each end as FormatValue writes it.
std::string ToString(const Bounds& b);

/// The verdict of an obligation from its margin: passed when the margin is certainly > 0
/// (margin.lo > 0), failed when certainly <= 0 (margin.hi <= 0), else inconclusive.
Verdict DecideMargin(const Bounds& margin);

/// The certifiers' outward rounding takes the FPU's default mode as its base: they refuse to run
/// under any other. @throws ParameterError naming `who` and the mode unless fegetround() is
/// FE_TONEAREST.
void RequireRoundToNearest(const std::string& who);

/// The verdict with its standing, as the CLI prints it: "passed, conditional: rests on bound.v
/// (measured)", "passed, proved: every hypothesis exogenous or proved", "failed", "inconclusive".
std::string DescribeVerdict(const Certificate& certificate);

/// "Arb 2.23.0, FLINT 2.9.0": the libraries behind the interval enclosures.
std::string IntervalLibraryVersion();

/// The certificate as JSON (numbers as hex floats, with decimal renderings beside them).
std::string FormatCertificateJson(const Certificate& certificate);

/// Reads a certificate. @throws CertificateError naming the field for malformed files.
Certificate ParseCertificateJson(const std::string& text, const std::string& source);

}  // namespace shoal::proofs
