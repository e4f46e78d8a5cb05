#!/usr/bin/python3
"""S1 (tt-lawnmower) in NumPy: the same equations as `shoal simulate S1`, for issue 20's
whole-process comparison. Only Debian's python3-numpy; run it with /usr/bin/python3.

What it integrates (docs: /work/shared/spec/EQUATIONS.md, thesis numbers in parentheses):
  - MEDUSA model (3.11)-(3.13) with the Table 3.2 coefficients, no current;
  - outer loop (4.11) on e' = e - [delta, 0] (4.1), (4.6), with the vector tanh (4.9) and the
    exact disturbance d_hat = d = pd_dot - Vc (S1's `disturbance: exact`);
  - inner loop (4.22) tau = -Kd (nu - nu_d) + D(nu) nu_d; thrusters off (tau as commanded);
  - delta = -0.02, K = diag(0.5, 0.5), n = 5, k_u = k_r = 10 (Sec. 7.1);
  - the lawnmower of SCENARIOS.md (core/guidance/mission.cc): 40 m line, 180 deg right turn of
    radius 10 m, 40 m line, 180 deg left turn, 40 m line, from (0, 0) heading East; the target
    moves at 0.5 m/s along it and rests at the end point after it;
  - start (0, -10) m, psi = 90 deg, at rest; classical RK4 at dt = 0.01 s over
    ceil(L / V / dt) = 36,567 steps, the controller evaluated at every RK4 stage from the
    stage's own time and state (core/sim/simulation.cc, continuous laws); a row every 10 steps
    (10 Hz) and at the last step, e taken from the state at the row's time.

  /usr/bin/python3 bench/numpy_s1.py --out DIR           # writes DIR/timeseries.csv
  /usr/bin/python3 bench/numpy_s1.py --compare SHOAL     # times both whole-process, checks agreement
"""

import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

# Table 3.2 (MEDUSA at the surface).
M_RB, IZ = 17.0, 1.0
X_UDOT, Y_VDOT, N_RDOT = -20.0, -30.0, -8.69
X_U, Y_V, N_R = -0.2, -50.0, -4.14
X_UU, Y_VV, N_RR = -25.0, -0.01, -6.23
M_U, M_V, M_R = M_RB - X_UDOT, M_RB - Y_VDOT, IZ - N_RDOT  # (3.13)
M_UV = M_U - M_V

# Sec. 7.1 gains.
DELTA = -0.02
K = np.diag([0.5, 0.5])
N_SAT = 5.0
K_U, K_R = 10.0, 10.0

VC = np.zeros(2)  # S1: no current
DT = 0.01
OUTPUT_EVERY = 10  # 10 Hz rows
SPEED = 0.5
X0 = np.array([0.0, -10.0, math.pi / 2.0, 0.0, 0.0, 0.0])


def rotation(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def make_lawnmower(leg=40.0, radius=10.0):
    """Chained segments as in Mission's constructor: (kind, s_start, length, p0, chi0, kappa, centre)."""
    spec = [("line", leg, 0.0), ("arc", radius, math.pi), ("line", leg, 0.0),
            ("arc", radius, -math.pi), ("line", leg, 0.0)]
    p = np.array([0.0, 0.0])
    chi = math.pi / 2.0  # East
    s = 0.0
    segs = []
    for kind, a, angle in spec:
        tangent = np.array([np.cos(chi), np.sin(chi)])
        if kind == "line":
            segs.append(("line", s, a, p.copy(), chi, 0.0, tangent))
            p = p + tangent * a
            s += a
        else:
            length = a * abs(angle)
            kappa = (1.0 if angle > 0 else -1.0) / a
            centre = p + rotation(chi) @ np.array([0.0, 1.0 / kappa])
            segs.append(("arc", s, length, p.copy(), chi, kappa, centre))
            chi += angle
            p = centre - rotation(chi) @ np.array([0.0, 1.0 / kappa])
            s += length
    return segs, s


SEGMENTS, LENGTH = make_lawnmower()
SEG_STARTS = np.array([seg[1] for seg in SEGMENTS])


def target(t):
    """pd, pd_dot (in {I}) at time t: the target at arc length V t, resting after the end."""
    s = t * SPEED
    i = max(int(np.searchsorted(SEG_STARTS, s, side="right")) - 1, 0)
    kind, s0, length, p0, chi0, kappa, extra = SEGMENTS[i]
    after = s > LENGTH
    s_local = length if after else s - s0
    speed = 0.0 if after else SPEED
    if kind == "line":
        return p0 + extra * s_local, extra * speed
    chi = chi0 + kappa * s_local
    cs = np.array([np.cos(chi), np.sin(chi)])
    return extra + np.array([cs[1], -cs[0]]) * (1.0 / kappa), cs * speed


def vector_tanh(x):
    """(4.9): x tanh(|x|)/|x| (a series for tanh(s)/s below s^2 = 1e-4, as core/math/scalar.h)."""
    s2 = x @ x
    if s2 < 1e-4:
        f = 1.0 + s2 * (-1.0 / 3.0 + s2 * (2.0 / 15.0 + s2 * (-17.0 / 315.0)))
    else:
        s = np.sqrt(s2)
        f = np.tanh(s) / s
    return x * f


def control(t, x, R):
    """Outer loop (4.11) with d_hat = pd_dot - Vc, then inner loop (4.22). Returns tau, u_d, r_d, e."""
    pd, pd_dot = target(t)
    e = R.T @ (x[:2] - pd)                                    # (4.1)
    e_prime = e - np.array([DELTA, 0.0])                      # (4.6)
    rhs = R.T @ (pd_dot - VC) - K @ vector_tanh(e_prime / N_SAT)
    u_d, r_d = rhs[0], -rhs[1] / DELTA                        # Gamma^-1 = diag(1, -1/delta)
    nu = x[3:]
    drag = np.array([-X_U, -Y_V, -N_R]) - np.array([X_UU, Y_VV, N_RR]) * np.abs(nu)  # D(nu)
    tau = np.array([drag[0] * u_d - K_U * (nu[0] - u_d),       # (4.22)
                    drag[2] * r_d - K_R * (nu[2] - r_d)])
    return tau, u_d, r_d, e


def state_derivative(x, tau, R):
    """(3.11)-(3.13)."""
    u, v, r = x[3], x[4], x[5]
    drag = np.array([-X_U, -Y_V, -N_R]) - np.array([X_UU, Y_VV, N_RR]) * np.abs(x[3:])
    xd = np.empty(6)
    xd[:2] = R @ x[3:5] + VC
    xd[2] = r
    xd[3] = (M_V * (v * r) - drag[0] * u + tau[0]) / M_U
    xd[4] = (-M_U * (u * r) - drag[1] * v) / M_V
    xd[5] = (M_UV * (u * v) - drag[2] * r + tau[1]) / M_R
    return xd


def field(t, x):
    R = rotation(x[2])
    return state_derivative(x, control(t, x, R)[0], R)


def simulate():
    steps = math.ceil(LENGTH / SPEED / DT - 1e-9)
    half = DT / 2.0
    x = X0.copy()
    rows = []
    for k in range(steps + 1):
        t = k * DT
        R = rotation(x[2])
        tau, u_d, r_d, e = control(t, x, R)                   # the law at (t, x), logged
        if k % OUTPUT_EVERY == 0 or k == steps:
            rows.append((t, *x, u_d, r_d, e[0], e[1], np.hypot(e[0], e[1])))
        if k == steps:
            break
        k1 = state_derivative(x, tau, R)                      # RK4, law at every stage
        k2 = field(t + half, x + k1 * half)
        k3 = field(t + half, x + k2 * half)
        k4 = field(t + DT, x + k3 * DT)
        x = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (DT / 6.0)
    return steps, np.array(rows)


COLUMNS = ["t", "x", "y", "psi", "u", "v", "r", "u_d", "r_d", "e_x", "e_y", "e"]


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for row in rows.tolist():
            f.write(",".join(repr(v) for v in row) + "\n")  # shortest round trip, as shoal


def read_csv(path, names):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, header.index(n)] for n in names}


def agreement(shoal_csv, numpy_csv):
    keys = ["t", "x", "y", "psi", "u", "v", "r", "e"]
    a = read_csv(shoal_csv, ["t"] + ["medusa/" + k for k in keys[1:]])
    b = read_csv(numpy_csv, keys)
    if a["t"].shape != b["t"].shape or np.max(np.abs(a["t"] - b["t"])) > 1e-9:
        sys.exit("row times differ: %d rows vs %d" % (a["t"].size, b["t"].size))
    return {k: float(np.max(np.abs(a["medusa/" + k] - b[k]))) for k in keys[1:]}, a["t"].size


def timed(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def compare(shoal, n_shoal, n_numpy):
    work = tempfile.mkdtemp(prefix="numpy_s1.")
    sdir, ndir = os.path.join(work, "shoal"), os.path.join(work, "numpy")
    shoal_cmd = [shoal, "simulate", "S1", "--out", sdir]
    numpy_cmd = [sys.executable, os.path.abspath(__file__), "--out", ndir]
    # One untimed run of each (warms the page cache) gives the trajectories to compare.
    subprocess.run(shoal_cmd, check=True, stdout=subprocess.DEVNULL)
    subprocess.run(numpy_cmd, check=True, stdout=subprocess.DEVNULL)
    diff, rows = agreement(os.path.join(sdir, "timeseries.csv"), os.path.join(ndir, "timeseries.csv"))
    # Timed runs, interleaved so that a change in the machine's load hits both.
    ts, tn = [], []
    for i in range(max(n_shoal, n_numpy)):
        if i < n_shoal:
            ts.append(timed(shoal_cmd))
        if i < n_numpy:
            tn.append(timed(numpy_cmd))
    ms, mn = statistics.median(ts), statistics.median(tn)
    print("shoal:  %s" % " ".join(shoal_cmd))
    print("numpy:  %s" % " ".join(numpy_cmd))
    print("python %s, numpy %s; %d CPUs" % (sys.version.split()[0], np.__version__, os.cpu_count()))
    print("agreement over %d rows (10 Hz), max |shoal - numpy|:" % rows)
    print("  " + "  ".join("%s %.3g" % (k, v) for k, v in diff.items()))
    print("shoal simulate S1, whole process, %d runs (s): %s" % (len(ts), " ".join("%.4f" % v for v in ts)))
    print("numpy_s1.py,       whole process, %d runs (s): %s" % (len(tn), " ".join("%.3f" % v for v in tn)))
    print("median: shoal %.4f s, numpy %.3f s, ratio numpy/shoal %.1f" % (ms, mn, mn / ms))
    shutil.rmtree(work)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", help="directory for timeseries.csv")
    ap.add_argument("--compare", metavar="SHOAL", help="path to the shoal executable")
    ap.add_argument("--runs", type=int, nargs=2, default=[5, 3], metavar=("N_SHOAL", "N_NUMPY"))
    args = ap.parse_args()
    if args.compare:
        compare(args.compare, *args.runs)
        return
    if not args.out:
        ap.error("give --out DIR or --compare SHOAL")
    t0 = time.perf_counter()
    steps, rows = simulate()
    t1 = time.perf_counter()
    os.makedirs(args.out, exist_ok=True)
    write_csv(os.path.join(args.out, "timeseries.csv"), rows)
    print("S1 in NumPy: %.2f s simulated, %d RK4 steps in %.3f s (%.1f us/step), %d rows"
          % (steps * DT, steps, t1 - t0, (t1 - t0) / steps * 1e6, len(rows)))


if __name__ == "__main__":
    main()
