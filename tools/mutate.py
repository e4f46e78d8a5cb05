#!/usr/bin/env python3
"""make mutate: single-point mutants of the equation, certificate and search code, one at a time.

Each mutant replaces one exact piece of a source file, rebuilds shoal_tests in build/ (the
release preset) and runs the test that must kill it; a mutant that survives (its test passes) is
a hole in the tests. The file is restored after every mutant, whatever happens. Run it before a
change to proofs/ lands (docs/reliability.md). Exit 0 when every mutant is killed, 1 otherwise,
2 when a mutant no longer applies (its text is not in the file: update the list).

    python3 tools/mutate.py            # every mutant
    python3 tools/mutate.py gamma      # the mutants whose name contains "gamma"
"""
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (name, file, original text, mutated text, Catch2 test spec that must fail with the mutant).
# A spec is a Catch2 test spec: a ',' in it separates alternatives, so name tests by a prefix and
# '*' rather than by a name with a comma. Each spec must match a test that passes unmutated.
MUTANTS = [
    ("gamma-norm-one", "proofs/prop42.cc",
     "const double gamma_norm = std::max(1.0, std::abs(in.delta.lo));",
     "const double gamma_norm = 1.0;",
     "Prop42: |Gamma| = max*"),
    ("outer-radius-check-dropped", "proofs/prop42.cc",
     "radius.verdict = Decide(I(in.outer_radius) - rho);",
     "radius.verdict = Verdict::kPassed;",
     "Prop42: a decrease radius past the search's outer radius fails*"),
    ("conclusions-kept-when-not-passed", "proofs/prop42.cc",
     "if (cert.verdict() != Verdict::kPassed) cert.conclusions.clear();",
     "",
     "Certificate: an inconclusive Prop. 4.2 search concludes nothing"),
    ("passed-margin-unchecked", "proofs/certificate.cc",
     "if (ob.verdict == Verdict::kPassed && !(ob.margin.lo > 0.0)) {",
     "if (false) {",
     "Certificate: a passed obligation without a positive margin*"),
    ("measured-counts-as-proved", "proofs/certificate.cc",
     "if (p.source == Source::kAssumed || p.source == Source::kMeasured)",
     "if (p.source == Source::kAssumed)",
     "Standing: measured or assumed hypotheses make a passed certificate conditional"),
    ("stored-verdict-unchecked", "proofs/certificate.cc",
     "if (stored != ToString(c.verdict())) {",
     "if (false) {",
     "Certificate: a written certificate rechecks*"),
    ("search-gradient-negated", "checks/worst_case/search.cc",
     "for (int i = 0; i < np_; ++i) grad[i] = -gp(i);",
     "for (int i = 0; i < np_; ++i) grad[i] = gp(i);",
     "SearchWithIpopt: every start climbs from its initial value without vertex steps"),
    ("sandwich-ignores-own-d-hat", "checks/worst_case/sandwich.cc",
     "in.d_tilde = std::max(signal, d_tilde);",
     "in.d_tilde = signal;",
     "CalcSandwich: a leader whose d_hat ignores the current*"),
    ("rate-runs-heading-surge", "core/sim/simulation.cc",
     "} else if (config_.controller == ControllerKind::kHeadingSurge) {",
     "} else if (true) {",
     "Sampled: rate on an outer-inner leader runs (4.11) sampled*"),
    ("hold-error-left-out-of-u-tilde", "core/sim/simulation.cc",
     "last_.law = Vector2<double>(now.u_d, now.r_d);",
     "last_.law = Vector2<double>(last_.u_d, last_.r_d);",
     "Sampled: u_d and r_d are held between the outer ticks*"),
]


def run(cmd):
    return subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def main():
    selected = [m for m in MUTANTS if len(sys.argv) < 2 or sys.argv[1] in m[0]]
    survivors, stale = [], []
    run(["cmake", "--build", "build", "--target", "shoal_tests", "-j", str(os.cpu_count() or 2)])
    for name, path, original, mutated, test in selected:
        # The killing test must exist and pass on the unmutated code, or a kill means nothing.
        listed = run(["build/bin/shoal_tests", test, "--list-test-names-only"]).stdout.strip()
        if not listed or run(["build/bin/shoal_tests", test]).returncode != 0:
            print(f"mutate: {name}: '{test}' matches no test, or fails unmutated: update tools/mutate.py")
            stale.append(name)
            continue
        full = os.path.join(ROOT, path)
        with open(full) as f:
            text = f.read()
        if text.count(original) != 1:
            print(f"mutate: {name}: its text is not (once) in {path}: update tools/mutate.py")
            stale.append(name)
            continue
        try:
            with open(full, "w") as f:
                f.write(text.replace(original, mutated, 1))
            build = run(["cmake", "--build", "build", "--target", "shoal_tests", "-j", str(os.cpu_count() or 2)])
            if build.returncode != 0:
                print(f"mutate: {name}: killed (does not build)")
                continue
            result = run(["build/bin/shoal_tests", test])
            if result.returncode == 0:
                print(f"mutate: {name}: SURVIVED '{test}'")
                survivors.append(name)
            else:
                print(f"mutate: {name}: killed by '{test}'")
        finally:
            with open(full, "w") as f:
                f.write(text)
            # Back to the sources as they are, before the next mutant's clean check.
            run(["cmake", "--build", "build", "--target", "shoal_tests", "-j", str(os.cpu_count() or 2)])
    print(f"mutate: {len(selected) - len(survivors) - len(stale)} of {len(selected)} killed"
          + (f", survivors: {', '.join(survivors)}" if survivors else "")
          + (f", stale: {', '.join(stale)}" if stale else ""))
    return 2 if stale else (1 if survivors else 0)


if __name__ == "__main__":
    sys.exit(main())
