#!/usr/bin/env python3
"""The Python bindings (python/shoal_module.cpp), run by ctest (python_bindings) with the
module on PYTHONPATH: the simulation's arrays and summary, the certificate and its recheck (a
forged copy refused), the laws against values computed in C++, and a bad input raising
shoal.ParameterError with the field named."""
import json
import sys

import numpy as np

import shoal


def check(condition, message):
    if not condition:
        print("FAILED:", message)
        sys.exit(1)


# The simulation: S1 as numpy arrays.
r = shoal.simulate("S1")
t = r["t"]
e = r["columns"]["medusa/e"]
check(isinstance(t, np.ndarray) and t.shape == e.shape and t.size > 3000, "S1's t and e are arrays of one length")
check(not r["diverged"], "S1 does not diverge")
check(abs(t[1] - t[0] - 0.1) < 1e-12, "rows 0.1 s apart (output_rate 10 Hz)")
arcs = [s for s in r["vehicles"][0]["segments"] if s["kind"] == "arc"]
check(len(arcs) == 2 and all(0.1 < s["max_e"] < 0.25 for s in arcs), "the arcs' max |e| is the thesis's 0.17-0.18 m")
# Overrides in the --set syntax.
short = shoal.simulate("S1", ["duration=20"])
check(short["t"][-1] == 20.0, "duration=20 ends at 20 s")
# A scenario as YAML text or as a dict of its fields: the same run.
text = "name: line\nmission: {speed: 0.5, segments: [{line: 40}]}\nvehicles:\n  - name: a\n"
from_text = shoal.simulate(text)
from_dict = shoal.simulate({"name": "line", "mission": {"speed": 0.5, "segments": [{"line": 40}]}, "vehicles": [{"name": "a"}]})
check(from_text["scenario"] == "line" and from_text["t"][-1] > 0, "a YAML text scenario runs")
check(np.array_equal(from_text["columns"]["a/e"], from_dict["columns"]["a/e"]), "a dict gives the same run as its YAML")
for bad_scenario, field in (({"duration": 1e9, "mission": {"segments": [{"line": 40}]}, "vehicles": [{"name": "a"}]}, "duration"),
                            (3, "scenario")):
    try:
        shoal.simulate(bad_scenario)
        check(False, "a bad scenario is refused")
    except shoal.ParameterError as error:
        check(field in str(error), "the error names " + field + ": " + str(error))
# The GIL is released while a run integrates: two threads, the same results.
import threading
results = [None, None]
def run(i):
    results[i] = shoal.simulate("S1")["columns"]["medusa/e"]
threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
for th in threads:
    th.start()
for th in threads:
    th.join()
check(np.array_equal(results[0], results[1]) and np.array_equal(results[0], e), "concurrent runs agree")

# The worst case and the geometry, as `shoal worst-case` and `shoal geometry` compute them (their
# JSON files' content): a short window, repeatable.
w = shoal.worst_case("S1", start=80, horizon=10, intervals=5, starts=1, max_iterations=10, screen_samples=8)
check(w["kind"].startswith("lower bound") and w["parameters"] == 10, "worst_case returns worst.json")
check(w["objective"]["value"] >= w["objective"]["nominal"], "the worst case is no better than the nominal run")
check(0.0 < w["sandwich"]["ratio"] <= 1.0, "the worst found stays under the certified bound")
again = shoal.worst_case("S1", start=80, horizon=10, intervals=5, starts=1, max_iterations=10, screen_samples=8)
check(json.dumps(w, sort_keys=True) == json.dumps(again, sort_keys=True), "the worst case repeats")
g = shoal.geometry("S2", min_separation=1.0)
check(g["scenario"] and g["separation"] and "certified_separation" in g, "geometry returns geometry.json")
for bad_radius in (float("nan"), -1.0):
    try:
        shoal.geometry("S2", min_separation=bad_radius)
        check(False, "a bad safety radius is refused")
    except shoal.ParameterError as error:
        check("min_separation" in str(error), "the geometry error names the field: " + str(error))
try:
    shoal.worst_case("S1", bound=0.0)
    check(False, "a zero bound is refused")
except shoal.ParameterError as error:
    check("worst_case.bound = 0" in str(error), "the worst-case error names the field: " + str(error))

# The certificate and its recheck.
c = shoal.certify_prop42(u_tilde=0.05, v=0.02)
check(c["verdict"] == "passed" and c["standing"] == "conditional", "S1's gains pass, conditional on assumed bounds")
lo, hi = c["conclusions"]["ultimate_bound_e_prime"]
check(lo == 0.0 and 1.0 < hi < 2.0, "the ultimate bound is about 1.5 m")
ok, mismatches = shoal.recheck(c["json"])
check(ok and not mismatches, "the certificate rechecks")
forged = json.loads(c["json"])
forged["conclusions"]["ultimate_bound_e_prime"]["hi"] = "0x1.0624dd2f1a9fcp-10"  # 1e-3
# An edit that leaves the decimal rendering behind is malformed: the parser refuses it.
try:
    shoal.recheck(json.dumps(forged))
    check(False, "an inconsistent edit is refused")
except shoal.ParameterError as error:
    check("ultimate_bound_e_prime" in str(error), "the parser names the edited field: " + str(error))
# A consistent forgery parses, and the recheck recomputes the conclusion and refuses it.
forged["conclusions"]["ultimate_bound_e_prime"]["decimal"] = "[0, 0.001]"
ok, mismatches = shoal.recheck(json.dumps(forged))
check(not ok and any("ultimate_bound_e_prime" in m for m in mismatches), "a forged conclusion is refused")
# Outside (4.16): failed, with no conclusions.
bad = shoal.certify_prop42(u_tilde=0.5)
check(bad["verdict"] == "failed" and not bad["conclusions"], "bounds outside (4.16) fail")

# The laws: zero error on a target moving at 0.5 m/s East, heading East: u_d = 0.5, r_d = 0.
outer = shoal.OuterLoop()
# e = R(psi)^T (p - pd) = [delta, 0] (e' = 0) for pd = p - R(psi) [delta, 0] = (0, 0.02) heading East.
u_d, r_d = outer.control((0.0, 0.0), np.pi / 2, (0.0, 0.02), (0.0, 0.5))
check(abs(u_d - 0.5) < 1e-12 and abs(r_d) < 1e-9, "(4.11) at zero error gives the feedforward")
inner = shoal.InnerLoop()
tau_u, tau_r = inner.control((0.5, 0.0, 0.0), 0.5, 0.0)
check(tau_u > 0.0 and tau_r == 0.0, "(4.22) holds the surge against drag and no yaw torque")

# Bad input: a ValueError naming the field.
try:
    shoal.OuterLoop(delta=0.0)
    check(False, "delta = 0 is refused")
except shoal.ParameterError as error:
    check("delta" in str(error), "the error names delta: " + str(error))

check(shoal.__version__.count(".") == 2, "__version__ is x.y.z: " + shoal.__version__)
print("python bindings: all checks passed (shoal " + shoal.__version__ + ")")
