"""shoal: leader-follower formation control of underactuated marine vehicles (Abreu, IST 2014),
with interval-arithmetic certificates and the checks that try to break them.

The commands of the `shoal` tool as calls, each returning what its file holds:

    simulate(scenario)      timeseries as numpy arrays, the per-segment summary
    certify(scenario, ...)  a certificate (Prop. 4.2, 4.6 or 5.27) as a dict
    recheck(json_text)      (ok, mismatches)
    worst_case(scenario)    worst.json's content
    geometry(scenario)      geometry.json's content
    tune(scenario, ...)     tune.json, the chosen box's certificate, the tuned scenario
    montecarlo(scenario)    montecarlo.json's content

`scenario` is a built-in id or name ("S1".."S6", "S4-improved", ...), a YAML file, YAML text or a
dict of the scenario's fields. Bad input raises shoal.ParameterError (a ValueError) with the
CLI's message; Ctrl-C raises KeyboardInterrupt (shoal.Interrupted, with the partial report, from
tune). The laws and estimators are small callables: OuterLoop (4.11), InnerLoop (4.22) on any
registered vehicle model (vehicle_models(): the MEDUSA, CyberShip II),
strategy3_target (5.4)-(5.14), Observer (5.20)/(5.43), LeaderEkf (6.16)-(6.19),
PathParameterKf (6.20)-(6.21), RelativeKf (6.22)-(6.26).

shoal.plot draws thesis-style figures from a simulate() result or a run's timeseries.csv
(matplotlib, Debian python3-matplotlib).
"""
from ._shoal import (  # noqa: F401  (the public API)
    __version__,
    InnerLoop,
    Interrupted,
    LeaderEkf,
    Observer,
    OuterLoop,
    ParameterError,
    PathParameterKf,
    RelativeKf,
    certify,
    certify_prop42,
    geometry,
    montecarlo,
    recheck,
    simulate,
    strategy3_target,
    tune,
    vehicle_models,
    worst_case,
)

__all__ = [
    "InnerLoop", "Interrupted", "LeaderEkf", "Observer", "OuterLoop", "ParameterError", "PathParameterKf",
    "RelativeKf", "certify",
    "certify_prop42", "geometry", "montecarlo", "plot", "recheck", "simulate", "strategy3_target", "tune",
    "vehicle_models", "worst_case",
]


def __getattr__(name):
    # shoal.plot imports matplotlib: only when it is used.
    if name == "plot":
        import importlib
        return importlib.import_module(".plot", __name__)
    raise AttributeError("module 'shoal' has no attribute " + repr(name))
