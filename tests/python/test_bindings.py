"""The Python bindings (python/shoal_module.cpp): the simulation's arrays and summary, the
certificate and its recheck (a forged copy refused), the laws and estimators against values
computed by hand, and bad input raising shoal.ParameterError with the field named."""
import json
import threading

import numpy as np
import pytest

import shoal


@pytest.fixture(scope="module")
def s1():
    return shoal.simulate("S1")


def test_simulate_returns_numpy_arrays(s1):
    t = s1["t"]
    e = s1["columns"]["medusa/e"]
    assert isinstance(t, np.ndarray) and t.shape == e.shape and t.size > 3000
    assert not s1["diverged"]
    assert abs(t[1] - t[0] - 0.1) < 1e-12  # output_rate 10 Hz
    arcs = [s for s in s1["vehicles"][0]["segments"] if s["kind"] == "arc"]
    assert len(arcs) == 2 and all(0.1 < s["max_e"] < 0.25 for s in arcs)  # the thesis's 0.17-0.18 m


def test_overrides_yaml_text_and_dict():
    assert shoal.simulate("S1", ["duration=20"])["t"][-1] == 20.0
    text = "name: line\nmission: {speed: 0.5, segments: [{line: 40}]}\nvehicles:\n  - name: a\n"
    from_text = shoal.simulate(text)
    from_dict = shoal.simulate({"name": "line", "mission": {"speed": 0.5, "segments": [{"line": 40}]},
                                "vehicles": [{"name": "a"}]})
    assert from_text["scenario"] == "line" and from_text["t"][-1] > 0
    assert np.array_equal(from_text["columns"]["a/e"], from_dict["columns"]["a/e"])


@pytest.mark.parametrize("scenario, field", [
    ({"duration": 1e9, "mission": {"segments": [{"line": 40}]}, "vehicles": [{"name": "a"}]}, "duration"),
    (3, "scenario"),
    ({"duration": float("nan"), "vehicles": [{"name": "a"}]}, "NaN"),
])
def test_bad_scenario_names_the_field(scenario, field):
    with pytest.raises(shoal.ParameterError, match=field):
        shoal.simulate(scenario)


def test_two_threads_agree(s1):
    results = [None, None]

    def run(i):
        results[i] = shoal.simulate("S1")["columns"]["medusa/e"]
    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert np.array_equal(results[0], results[1]) and np.array_equal(results[0], s1["columns"]["medusa/e"])


def test_worst_case_and_geometry():
    w = shoal.worst_case("S1", start=80, horizon=10, intervals=5, starts=1, max_iterations=10, screen_samples=8)
    assert w["kind"].startswith("lower bound") and w["parameters"] == 10
    assert w["objective"]["value"] >= w["objective"]["nominal"]
    assert 0.0 < w["sandwich"]["ratio"] <= 1.0
    again = shoal.worst_case("S1", start=80, horizon=10, intervals=5, starts=1, max_iterations=10, screen_samples=8)
    assert json.dumps(w, sort_keys=True) == json.dumps(again, sort_keys=True)
    g = shoal.geometry("S2", min_separation=1.0)
    assert g["scenario"] and g["separation"] and "certified_separation" in g
    for bad_radius in (float("nan"), -1.0):
        with pytest.raises(shoal.ParameterError, match="min_separation"):
            shoal.geometry("S2", min_separation=bad_radius)
    with pytest.raises(shoal.ParameterError, match="worst_case.bound = 0"):
        shoal.worst_case("S1", bound=0.0)


def test_worst_case_against_the_closed_loop_certificate():
    # S1 starts 10 m off its target, outside every certified set: the claim would not cover a
    # window from t = 0, so no certificate is made and the sandwich says why.
    w = shoal.worst_case("S1", start=0, horizon=10, intervals=5, starts=1, max_iterations=3,
                         screen_samples=4, bound=1e-4, certificate="closed-loop")
    sandwich = w["sandwich"]
    assert not sandwich["available"] and not sandwich["counterexample"]
    assert "would not cover the window, so it was not made" in sandwich["reason"]
    assert sandwich["certificate"]["proposition"] == "closed-loop"
    assert sandwich["certificate"]["verdict"] == "not made"
    assert sandwich["certificate"]["start_level_ratio"] > 1.0
    with pytest.raises(shoal.ParameterError, match="certificate = proof: must be one of closed-loop, measured, nominal"):
        shoal.worst_case("S1", certificate="proof")
    with pytest.raises(shoal.ParameterError, match="must be a mission leader with certificate"):
        shoal.worst_case("S2", vehicle="follower1", certificate="closed-loop")


def test_certificate_and_recheck():
    c = shoal.certify_prop42(u_tilde=0.05, v=0.02)
    assert c["verdict"] == "passed" and c["standing"] == "conditional"
    lo, hi = c["conclusions"]["ultimate_bound_e_prime"]
    assert lo == 0.0 and 1.0 < hi < 2.0  # about 1.5 m
    ok, mismatches = shoal.recheck(c["json"])
    assert ok and not mismatches
    forged = json.loads(c["json"])
    forged["conclusions"]["ultimate_bound_e_prime"]["hi"] = "0x1.0624dd2f1a9fcp-10"  # 1e-3
    # An edit that leaves the decimal rendering behind is malformed: the parser refuses it.
    with pytest.raises(shoal.ParameterError, match="ultimate_bound_e_prime"):
        shoal.recheck(json.dumps(forged))
    # A consistent forgery parses, and the recheck recomputes the conclusion and refuses it.
    forged["conclusions"]["ultimate_bound_e_prime"]["decimal"] = "[0, 0.001]"
    ok, mismatches = shoal.recheck(json.dumps(forged))
    assert not ok and any("ultimate_bound_e_prime" in m for m in mismatches)
    bad = shoal.certify_prop42(u_tilde=0.5)  # outside (4.16): failed, no conclusions
    assert bad["verdict"] == "failed" and not bad["conclusions"]


def test_laws():
    # Zero error on a target moving at 0.5 m/s East, heading East: u_d = 0.5, r_d = 0.
    # e = R(psi)^T (p - pd) = [delta, 0] (e' = 0) for pd = p - R(psi) [delta, 0] = (0, 0.02).
    u_d, r_d = shoal.OuterLoop().control((0.0, 0.0), np.pi / 2, (0.0, 0.02), (0.0, 0.5))
    assert abs(u_d - 0.5) < 1e-12 and abs(r_d) < 1e-9
    tau_u, tau_r = shoal.InnerLoop().control((0.5, 0.0, 0.0), 0.5, 0.0)
    assert tau_u > 0.0 and tau_r == 0.0  # (4.22) holds the surge against drag, no yaw torque
    with pytest.raises(shoal.ParameterError, match="delta"):
        shoal.OuterLoop(delta=0.0)


def test_inner_loop_on_each_vehicle_model():
    models = shoal.vehicle_models()
    assert list(models) == ["medusa", "cybership2"]
    assert models["medusa"]["coefficients"]["m"] == 17.0 and "Table 3.2" in models["medusa"]["description"]
    # (4.22) at the reference (u = u_d, r = r_d = 0) is the drag: tau_u = -(X_u u + X_uu |u| u).
    for name, entry in models.items():
        law = shoal.InnerLoop(model=name)
        assert law.model == name
        tau_u, tau_r = law.control((0.3, 0.0, 0.0), 0.3, 0.0)
        assert tau_u > 0.0 and abs(tau_r) < 1e-12
    medusa = shoal.InnerLoop().control((0.3, 0.0, 0.0), 0.3, 0.0)[0]
    ship = shoal.InnerLoop(model="cybership2").control((0.3, 0.0, 0.0), 0.3, 0.0)[0]
    assert medusa != ship
    # A dict is a scenario file's model map: the type's defaults for the keys not given.
    heavier = shoal.InnerLoop(model={"type": "medusa", "X_u": 2 * models["medusa"]["coefficients"]["X_u"]})
    c = models["medusa"]["coefficients"]
    assert heavier.control((0.3, 0.0, 0.0), 0.3, 0.0)[0] == pytest.approx(
        -(2 * c["X_u"] * 0.3 + c["X_uu"] * 0.3 * 0.3), rel=1e-12)
    with pytest.raises(shoal.ParameterError, match="model.type = boat: must be one of: medusa, cybership2"):
        shoal.InnerLoop(model={"type": "boat"})
    with pytest.raises(shoal.ParameterError, match="model.Iz_typo = 1.0: unknown key; allowed here: type, m, Iz"):
        shoal.InnerLoop(model={"Iz_typo": 1.0})
    with pytest.raises(shoal.ParameterError, match="model.m = -1"):
        shoal.InnerLoop(model={"m": -1.0})
    for bad in ("heavy", "25", True, None, [1.0], 10 ** 400):
        with pytest.raises(shoal.ParameterError, match="model.m = .*: must be a number"):
            shoal.InnerLoop(model={"m": bad})
    with pytest.raises(shoal.ParameterError, match="model = 3: must be a model name"):
        shoal.InnerLoop(model=3)
    assert shoal.InnerLoop(model={"m": np.float32(20.0)}).control((0.3, 0.0, 0.0), 0.3, 0.0)[0] > 0
    # The MEDUSA's numbers under another type would mix the two models: refused, as in a file.
    with pytest.raises(shoal.ParameterError, match="model.type = cybership2: the dict holds the MEDUSA's"):
        shoal.InnerLoop(model={**models["medusa"]["coefficients"], "type": "cybership2"})


def test_strategy3_target_on_a_straight():
    # Leader heading North at 0.5 m/s, follower 5 m behind and 3 m to the right (East) of it, on
    # its target, heading North: offset (-5, 3), e = 0, pd_dot = the leader's velocity.
    t = shoal.strategy3_target(V_L=0.5, chi_L=0.0, w_L=0.0, usbl_B=(5.0, -3.0), psi=0.0, dx=5.0, dy=3.0)
    assert t["offset_I"] == pytest.approx((-5.0, 3.0), abs=1e-12)
    assert t["e"] == pytest.approx((0.0, 0.0), abs=1e-12)
    assert t["pd_dot_I"] == pytest.approx((0.5, 0.0), abs=1e-12)
    # Turning right (w_L > 0): the target's course lags the leader's by kappa dx (5.4).
    turning = shoal.strategy3_target(V_L=0.5, chi_L=0.0, w_L=0.05, usbl_B=(5.0, -3.0), psi=0.0, dx=5.0, dy=3.0)
    assert turning["chi_target"] == pytest.approx(-0.05 / 0.5 * 5.0)
    with pytest.raises(shoal.ParameterError, match="dx"):
        shoal.strategy3_target(0.5, 0.0, 0.0, (5.0, 0.0), 0.0, -1.0, 0.0)


def test_observer_finds_a_constant_current():
    # Upper observer (5.20): e = p - pL with e_dot = z + Vc. Fed the true e of a current (0.1, -0.05)
    # it converges to it; a NaN measurement is skipped and counted.
    obs = shoal.Observer("upper", step=0.1)
    vc = np.array([0.1, -0.05])
    z = np.array([0.2, 0.0])
    e = np.zeros(2)
    for _ in range(600):
        obs.step(tuple(z), tuple(e))
        e = e + 0.1 * (z + vc)
    assert np.allclose(obs.estimate, vc, atol=1e-3)
    obs.step(tuple(z), (float("nan"), 0.0))
    assert obs.skipped_updates == 1
    with pytest.raises(shoal.ParameterError, match="kind"):
        shoal.Observer("middle")
    with pytest.raises(shoal.ParameterError, match="damping"):
        shoal.Observer("lower", damping=-1.0)


def test_relative_kf_fuses_and_gates():
    kf = shoal.RelativeKf()
    R = np.eye(2) * 0.01
    assert kf.predict(0.0, (0.1, 0.0), 0.2)
    assert kf.update_position(0.2, (0.02, 0.0), R) == "fused"
    assert kf.e == pytest.approx((0.02, 0.0), abs=1e-4)
    for k in range(1, 200):  # settle, then a 100 m outlier is gated out
        kf.predict(0.2 * k, (0.1, 0.0), 0.2)
        kf.update_position(0.2 * (k + 1), (0.02 + 0.02 * k, 0.0), R)
    assert kf.update_position(kf.time, (100.0, 0.0), R) == "rejected_outlier"
    assert kf.update_position(kf.time + 1.0, (0.0, 0.0), R) == "from_future"
    assert kf.counters["rejected_outlier"] == 1 and kf.counters["from_future"] == 1
    with pytest.raises(shoal.ParameterError, match="sign"):
        shoal.RelativeKf(sign=0)


def test_version():
    assert shoal.__version__.count(".") == 2


def test_leader_ekf_tracks_a_straight_line():
    # The leader at 0.5 m/s heading East (chi = pi/2) with exact fixes at 1 Hz: V and chi converge.
    ekf = shoal.LeaderEkf(gps_sigma=0.1)
    ekf.reset(np.array([0.4, 1.4, 0.0, 0.0, 0.0]), np.diag([1.0, 1.0, 0.01, 1.0, 1.0]))
    for k in range(1, 121):
        for _ in range(5):
            assert ekf.predict(0.2)
        assert ekf.update_gps((0.0, 0.5 * k)) == "fused"
    V, chi = ekf.state[0], ekf.state[1]
    assert V == pytest.approx(0.5, abs=0.01) and chi == pytest.approx(np.pi / 2, abs=0.01)
    assert not ekf.predict(-1.0) and ekf.counters["predict_skipped"] == 1
    with pytest.raises(shoal.ParameterError, match="gps_sigma"):
        shoal.LeaderEkf(gps_sigma=0.0)


def test_path_parameter_kf_fuses_a_late_broadcast():
    kf = shoal.PathParameterKf()
    kf.reset(np.zeros(3), np.eye(3))
    for _ in range(25):  # 5 s
        kf.predict(0.2)
    assert kf.update_broadcast(2.0, np.array([0.5, 0.1, 0.0])) == "fused"  # valid at t = 3 s
    assert kf.state[0] == pytest.approx(0.5, abs=0.05) and kf.time == pytest.approx(5.0)
    assert kf.update_broadcast(-1.0, np.array([0.5, 0.1, 0.0])) == "from_future"
    assert kf.counters["fused"] == 1 and kf.counters["from_future"] == 1
