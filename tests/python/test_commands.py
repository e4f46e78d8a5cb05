"""The commands as calls return what the CLI writes: the same certificate, tune.json,
montecarlo.json, worst.json and timeseries.csv (a NumPy round trip), the same error messages;
and Ctrl-C stops long work (shoal.Interrupted with tune's partial report)."""
import os
import signal
import threading
import time

import numpy as np
import pytest

import shoal
from conftest import read_json



def test_certify_equals_the_cli(cli, tmp_path):
    cli("certify", "S1", "--out", tmp_path / "c.json")
    assert shoal.certify("S1") == read_json(tmp_path / "c.json")
    cli("certify", "S2", "--all", "--out", tmp_path / "all")
    every = shoal.certify("S2", all=True)
    assert sorted(every) == sorted(p[:-5] for p in os.listdir(tmp_path / "all") if p.endswith(".json"))
    for name, certificate in every.items():
        assert certificate == read_json(tmp_path / "all" / (name + ".json")), name


def test_certify_given_bounds_and_standing():
    c = shoal.certify("S1", u_tilde=0.05, v=0.02, d_tilde=0.0)
    assert c["verdict"] == "passed"
    assert c["provenance"]["bound.u_tilde"]["source"] == "assumed"
    measured = shoal.certify("S1")
    assert measured["provenance"]["bound.u_tilde"]["source"] == "measured"
    ok, mismatches = shoal.recheck(__import__("json").dumps(c))
    assert ok and not mismatches


@pytest.mark.parametrize("kwargs, message", [
    ({"vehicle": "nobody"}, "--vehicle = nobody"),
    ({"prop": "9.9"}, '--prop: "9.9" is not one shoal certifies'),
    ({"from_": 1e6}, "--from"),
    ({"bound_factor": 0.5}, "factor"),
])
def test_certify_errors_are_the_clis(cli, kwargs, message):
    with pytest.raises(shoal.ParameterError, match=message) as error:
        shoal.certify("S1", **kwargs)
    option = {"vehicle": "--vehicle", "prop": "--prop", "from_": "--from", "bound_factor": "--bound-factor"}
    key, value = next(iter(kwargs.items()))
    done = cli("certify", "S1", option[key], value, "--out", "/tmp/unused.json", check=False)
    assert done.returncode != 0
    if key != "prop":  # the CLI's parser refuses --prop 9.9 before shoal sees it
        assert str(error.value) in done.stderr + done.stdout


def test_tune_equals_the_cli(cli, tmp_path):
    cli("tune", "S1", "--divisions", 2, "--refinements", 1, "--out", tmp_path / "tune")
    r = shoal.tune("S1", divisions=2, refinements=1)
    assert r["code"] == 0 and not r["interrupted"]
    assert r["tune"] == read_json(tmp_path / "tune" / "tune.json")
    assert r["certificate"] == read_json(tmp_path / "tune" / "certificate.json")
    with open(tmp_path / "tune" / "tuned-scenario.yaml", encoding="utf-8") as f:
        assert r["tuned_scenario"] == f.read()
    assert any(m.startswith("tuned: k = ") for m in r["messages"])
    ok, _ = shoal.recheck(__import__("json").dumps(r["certificate"]))
    assert ok


def test_tune_rate_refuses_what_the_sampled_certificate_does_not_pass():
    r = shoal.tune("S1", k=(0.6, 0.604), n=(4.98, 5.02), delta=(-0.0201, -0.0199), u_tilde=0.2,
                   v=0.03, divisions=1, refinements=0, rate=500.0, rate_max_boxes=20, rate_tries=1)
    assert r["code"] == 1 and r["sampled_certificate"] is None and r["tuned_scenario"] is None
    assert r["tune"]["rate"]["accepted"] is False and len(r["tune"]["rate"]["tries"]) == 1
    with pytest.raises(shoal.ParameterError, match="--rate"):
        shoal.tune("S1", rate=0.0)
    with pytest.raises(shoal.ParameterError, match="--rate"):
        shoal.tune("S1", rate=float("nan"))


def test_tune_errors_name_the_option():
    with pytest.raises(shoal.ParameterError, match="--weights"):
        shoal.tune("S1", weights=[1, 1, 1])
    with pytest.raises(shoal.ParameterError, match="--max-tau-u"):
        shoal.tune("S1", max_tau_u=10.0)


def test_montecarlo_equals_the_cli(cli, tmp_path):
    cli("montecarlo", "S4", "--runs", 2, "--set", "duration=150", "--out", tmp_path / "mc")
    m = shoal.montecarlo("S4", ["duration=150"], runs=2, threads=2)
    assert m == read_json(tmp_path / "mc" / "montecarlo.json")
    with pytest.raises(shoal.ParameterError, match="--runs"):
        shoal.montecarlo("S4", runs=1)


def test_worst_case_equals_the_cli(cli, tmp_path):
    args = dict(start=80, horizon=10, intervals=5, starts=1, max_iterations=10, screen_samples=8)
    cli("worst-case", "S1", "--start", 80, "--horizon", 10, "--intervals", 5, "--starts", 1, "--max-iterations", 10,
        "--screen-samples", 8, "--out", tmp_path / "wc")
    assert shoal.worst_case("S1", **args) == read_json(tmp_path / "wc" / "worst.json")


def test_simulate_round_trips_the_clis_csv(cli, tmp_path):
    # The arrays equal the CLI's timeseries.csv, read back by NumPy, to the last bit (the CSV holds
    # shortest round-trip decimals).
    cli("simulate", "S3", "--out", tmp_path / "s3")
    table = np.genfromtxt(tmp_path / "s3" / "timeseries.csv", delimiter=",", names=True, deletechars="")
    r = shoal.simulate("S3")
    assert np.array_equal(table["t"], r["t"])
    for name, column in r["columns"].items():
        assert np.array_equal(table[name], column, equal_nan=True), name
    assert set(table.dtype.names) - {"t"} <= set(r["columns"]) | {n for n in table.dtype.names if "segment" in n}


def interrupt_after(seconds):
    """Sends this process SIGINT (Ctrl-C) after `seconds`, from another thread."""
    timer = threading.Timer(seconds, os.kill, args=(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_tune_with_its_partial_report():
    began = time.monotonic()
    timer = interrupt_after(0.5)
    with pytest.raises(shoal.Interrupted) as stopped:
        # The branch and bound for every candidate: 113 candidates, about 14 s uninterrupted.
        shoal.tune("S1", divisions=4, refinements=6, method="bnb")
    timer.join()
    assert time.monotonic() - began < 10.0
    assert isinstance(stopped.value, KeyboardInterrupt)
    partial = stopped.value.partial
    assert partial["interrupted"] and partial["tune"]["interrupted"] and partial["code"] == 130
    assert len(partial["tune"]["candidates"]) < 113  # 0 when the signal comes before the first


def test_ctrl_c_stops_the_monte_carlo_and_the_worst_case():
    for work in (lambda: shoal.montecarlo("S4", runs=400),
                 lambda: shoal.worst_case("S1", starts=8, max_iterations=400, screen_samples=4000)):
        began = time.monotonic()
        timer = interrupt_after(0.5)
        with pytest.raises(KeyboardInterrupt):
            work()
        timer.join()
        assert time.monotonic() - began < 10.0
    # The module works on after an interruption.
    assert shoal.simulate("S1", ["duration=5"])["t"][-1] == 5.0
