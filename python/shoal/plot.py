"""Thesis-style figures of a shoal run (matplotlib): Figs. 7.1-7.8 of Abreu (IST 2014), redrawn
from a `shoal.simulate` result or from a run's folder (`shoal simulate S3 --out DIR` writes
DIR/timeseries.csv and DIR/summary.json).

    import shoal, shoal.plot
    fig = shoal.plot.figure(shoal.simulate("S3"))      # Fig. 7.4 for S3 (morph-5)
    fig.savefig("S3.png", dpi=150)
    shoal.plot.formation(shoal.simulate("S3"), times=[100, 200])   # Fig. 7.3's kind of view

From a shell: python3 -m shoal.plot DIR [--figure 7.4] [--out S3.png]

Every figure: axes labelled "Name (unit)", legends outside the data (to the right of each
panel), an entry for every series drawn, headings unwrapped (no jump at +-180 deg), East to
the right and North up, and vehicle outlines at chosen instants on the trajectory panels.
"""
import argparse
import csv
import json
import math
import os

import numpy as np

import matplotlib
import matplotlib.pyplot as plt
from matplotlib.patches import Polygon

__all__ = ["Run", "load", "figure", "formation", "FIGURES", "outline"]


class Run:
    """A run's time series by vehicle: run.t, run.vehicles (names, in order), run(v, "e")."""

    def __init__(self, t, columns, scenario="", vehicles=None):
        self.t = np.asarray(t, dtype=float)
        self.columns = {k: np.asarray(v, dtype=float) for k, v in columns.items()}
        self.scenario = scenario
        names = []
        for key in self.columns:
            name = key.split("/", 1)[0]
            if "/" in key and name not in names:
                names.append(name)
        # role and follows per vehicle (the topology), when known
        self.info = {v["name"]: v for v in (vehicles or [])}
        self.vehicles = [v["name"] for v in vehicles] if vehicles else names

    def has(self, vehicle, signal):
        return vehicle + "/" + signal in self.columns

    def __call__(self, vehicle, signal):
        return self.columns[vehicle + "/" + signal]

    def role(self, vehicle):
        return self.info.get(vehicle, {}).get("role", "")

    def follows(self, vehicle):
        return self.info.get(vehicle, {}).get("follows", [])

    def followers(self):
        return [v for v in self.vehicles if self.role(v) not in ("", "leader")] or self.vehicles[1:]


def _flow_topology(lines):
    """{vehicle: [followed...]} from summary.json's information_flow lines ("v2 USBL -> v3:
    position of v1 relative to v3", "v2, v3 pingers -> v4: ranges d1, d2")."""
    out = {}
    for line in lines:
        head, _, what = line.partition(": ")
        parts = [p.strip() for p in head.split("->")]
        words = what.split()
        if len(parts) == 2 and what.startswith("position of ") and len(words) >= 6:
            out[words[5]] = [words[2]]
        elif len(parts) == 2 and what.startswith("ranges"):
            out[parts[1]] = [p.strip() for p in parts[0].replace("pingers", "").split(",")]
    return out


def load(run):
    """A Run from a shoal.simulate() result, a Run, a run folder or its timeseries.csv."""
    if isinstance(run, Run):
        return run
    if isinstance(run, dict):
        return Run(run["t"], run["columns"], run.get("scenario", ""), run.get("vehicles"))
    path = os.fspath(run)
    folder = path if os.path.isdir(path) else os.path.dirname(path)
    csv_path = os.path.join(path, "timeseries.csv") if os.path.isdir(path) else path
    with open(csv_path, newline="", encoding="utf-8") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(x) if x not in ("", "nan") else math.nan for x in row] for row in reader]
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    columns = {name: data[:, i] for i, name in enumerate(header) if name != "t"}
    scenario, vehicles = "", None
    summary_path = os.path.join(folder, "summary.json")
    if os.path.exists(summary_path):
        with open(summary_path, encoding="utf-8") as f:
            summary = json.load(f)
        scenario = summary.get("scenario", "")
        topology = _flow_topology(summary.get("information_flow", []))
        vehicles = [{"name": v["name"], "role": v.get("role", ""), "follows": topology.get(v["name"], [])}
                    for v in summary.get("vehicles", [])]
    return Run(data[:, header.index("t")], columns, scenario, vehicles)


def outline(north, east, psi, length=1.6, width=0.5):
    """A vehicle's outline (bow, shoulders, stern) at (north, east) with heading psi (rad, from
    North clockwise), as (East, North) vertices for a plot with East to the right."""
    body = np.array([[0.5, 0.0], [0.2, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.2, -0.5]]) * [length, width]
    c, s = math.cos(psi), math.sin(psi)
    n = north + body[:, 0] * c - body[:, 1] * s
    e = east + body[:, 0] * s + body[:, 1] * c
    return np.column_stack([e, n])


def _legend(ax):
    """The legend outside the data, to the right of the panel."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8, frameon=False)


def _colours(run):
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    return {v: cycle[i % len(cycle)] for i, v in enumerate(run.vehicles)}


def _index(run, time):
    return int(np.clip(np.searchsorted(run.t, time), 0, len(run.t) - 1))


def _default_times(run, count=4):
    return list(np.linspace(run.t[0], run.t[-1], count + 2)[1:-1])


def _draw_vehicles(ax, run, times, colours, scale=1.0, label=True):
    for time in times:
        k = _index(run, time)
        for v in run.vehicles:
            if not run.has(v, "x"):
                continue
            ax.add_patch(Polygon(outline(run(v, "x")[k], run(v, "y")[k], run(v, "psi")[k], 1.6 * scale, 0.5 * scale),
                                 closed=True, facecolor=colours[v], edgecolor="black", linewidth=0.6, zorder=5))
        if label and run.vehicles and run.has(run.vehicles[0], "x"):
            lead = run.vehicles[0]
            ax.annotate("t = %g s" % round(run.t[k]), (run(lead, "y")[k], run(lead, "x")[k]), textcoords="offset points",
                        xytext=(6, 6), fontsize=7)


def _trajectories(ax, run, times=None, believed=False, vehicles=None, scale=None):
    colours = _colours(run)
    vehicles = vehicles or run.vehicles
    for v in vehicles:
        ax.plot(run(v, "y"), run(v, "x"), color=colours[v], linewidth=1.0, label=v)
        if believed and run.has(v, "p_hat_x"):
            ax.plot(run(v, "p_hat_y"), run(v, "p_hat_x"), color=colours[v], linewidth=0.7, linestyle="--",
                    label=v + " believed")
    first = vehicles[0]
    if run.has(first, "pd_x"):
        ax.plot(run(first, "pd_y"), run(first, "pd_x"), color="0.5", linewidth=0.8, linestyle=":",
                label="target of " + first)
    if scale is None:  # outlines readable at the plot's extent: about 1/40 of it
        xs = np.concatenate([run(v, "y") for v in vehicles])
        ys = np.concatenate([run(v, "x") for v in vehicles])
        scale = max(1.0, max(np.nanmax(xs) - np.nanmin(xs), np.nanmax(ys) - np.nanmin(ys)) / 40.0 / 1.6)
    _draw_vehicles(ax, run, _default_times(run) if times is None else times, colours, scale)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    _legend(ax)


def _converged_from(run, vehicle, threshold=0.5):
    """The first time after which |e| stays under threshold (the end of the transient)."""
    e = run(vehicle, "e")
    above = np.nonzero(~(e < threshold))[0]
    return run.t[min(above[-1] + 1, len(e) - 1)] if above.size else run.t[0]


def _series(ax, run, pairs, ylabel, after=None, log=False):
    """Lines of (vehicle, signal, label[, style]) against time."""
    colours = _colours(run)
    k0 = 0 if after is None else _index(run, after)
    for item in pairs:
        v, signal, label = item[:3]
        style = item[3] if len(item) > 3 else {}
        if not run.has(v, signal):
            continue
        y = run(v, signal)
        if signal in ("psi", "psi_d"):
            y = _unwrapped_degrees(y)
        ax.plot(run.t[k0:], y[k0:], label=label, linewidth=0.9, **({"color": colours[v]} | style))
    ax.set_xlabel("Time (s)")
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    ax.grid(True, linewidth=0.3)
    _legend(ax)


def _unwrapped_degrees(psi):
    """A heading (rad) in degrees without the jumps of wrapping, across NaN gaps (as the tool's
    figures draw it, io::UnwrappedDegrees)."""
    out = np.full(len(psi), np.nan)
    finite = np.isfinite(psi)
    if finite.any():
        out[finite] = np.degrees(np.unwrap(psi[finite]))
        out[finite] -= 360.0 * np.floor(out[finite][0] / 360.0)  # the first in [0, 360)
    return out


def _panel_title(ax, letter, text):
    ax.set_title("(%s) %s" % (letter, text), fontsize=9, loc="left")


def _grid(rows, cols, title, width=13.0, height=None):
    fig, axes = plt.subplots(rows, cols, figsize=(width, height or 3.2 * rows), constrained_layout=True, squeeze=False)
    fig.suptitle(title, fontsize=11)
    return fig, list(axes.flat)


def fig_7_1(run):
    """S1: trajectory tracking of one MEDUSA (Fig. 7.1): trajectory with outlines, e_x, e_y and
    |e| (the whole run and, in log scale, after the transient), u, u_d, v, r, r_d."""
    v = run.vehicles[0]
    fig, ax = _grid(2, 3, "Fig. 7.1: trajectory tracking (" + (run.scenario or v) + ")")
    _trajectories(ax[0], run)
    _panel_title(ax[0], "a", "trajectory and target")
    _series(ax[1], run, [(v, "e_x", "e_x", {"color": "C0"}), (v, "e_y", "e_y", {"color": "C1"}),
                         (v, "e", "|e|", {"color": "C2"})], "Tracking error (m)")
    _panel_title(ax[1], "b", "tracking error")
    t0 = _converged_from(run, v)
    _series(ax[2], run, [(v, "e", "|e| after %g s" % round(t0), {"color": "C2"})], "|e| (m)", after=t0, log=True)
    _panel_title(ax[2], "c", "converged error (log scale)")
    _series(ax[3], run, [(v, "u", "u", {"color": "C0"}), (v, "u_d", "u_d", {"color": "C1", "linestyle": "--"}),
                         (v, "v", "v", {"color": "C2"})], "Speed (m/s)")
    _panel_title(ax[3], "d", "surge and sway")
    _series(ax[4], run, [(v, "r", "r", {"color": "C0"}), (v, "r_d", "r_d", {"color": "C1", "linestyle": "--"})],
            "Yaw rate (rad/s)")
    _panel_title(ax[4], "e", "yaw rate")
    _series(ax[5], run, [(v, "psi", "psi", {"color": "C0"}), (v, "psi_d", "psi_d", {"color": "C1", "linestyle": "--"})],
            "Heading (deg)")
    _panel_title(ax[5], "f", "heading (unwrapped)")
    return fig


def fig_7_2(run):
    """S2: upper segment with current (Fig. 7.2): trajectories, |e| per vehicle, current
    estimates (North, East) per follower, headings."""
    fig, ax = _grid(2, 2, "Fig. 7.2: upper-segment formation with current (" + run.scenario + ")", width=12.0)
    _trajectories(ax[0], run)
    _panel_title(ax[0], "a", "trajectories")
    t0 = max(_converged_from(run, v) for v in run.vehicles)
    _series(ax[1], run, [(v, "e", v) for v in run.vehicles], "|e| (m)", after=t0, log=True)
    _panel_title(ax[1], "b", "|e| after the transient (log scale)")
    _estimates_and_headings(ax, run, run.followers())
    return fig


def _north_east(run, vehicles, signal):
    """An estimate's North (solid) and East (dashed) components, in each vehicle's colour."""
    pairs = []
    for v in vehicles:
        pairs += [(v, signal + "_x", v + " North"), (v, signal + "_y", v + " East", {"linestyle": "--"})]
    return pairs


def _estimates_and_headings(ax, run, followers):
    """Panels (c), the followers' current estimates North and East, and (d), every heading."""
    _series(ax[2], run, _north_east(run, [f for f in followers if run.has(f, "vc_hat_x")], "vc_hat"),
            "Current estimate (m/s)")
    _panel_title(ax[2], "c", "current estimates")
    _series(ax[3], run, [(v, "psi", v) for v in run.vehicles], "Heading (deg)")
    _panel_title(ax[3], "d", "headings (unwrapped)")


def formation(run, times=None, scale=1.5, ax=None):
    """The formation as vehicle outlines at chosen instants (default: four, evenly spaced), with
    the leader-follower topology drawn at the first: a solid arrow for relative-position
    following, a dashed one for range-only (Fig. 7.3's convention)."""
    run = load(run)
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(9.0, 6.0), constrained_layout=True)
    times = _default_times(run) if times is None else list(times)
    colours = _colours(run)
    for v in run.vehicles:
        ax.plot(run(v, "y"), run(v, "x"), color=colours[v], linewidth=0.5, alpha=0.5, label=v)
    _draw_vehicles(ax, run, times, colours, scale)
    k = _index(run, times[0])
    drawn = set()
    for v in run.vehicles:
        for leader in run.follows(v):
            if leader not in run.vehicles:
                continue
            ranges = run.role(v) == "ranges"
            style = "dashed" if ranges else "solid"
            label = ("follows by ranges" if ranges else "follows by relative position") if style not in drawn else None
            drawn.add(style)
            ax.annotate("", xy=(run(leader, "y")[k], run(leader, "x")[k]), xytext=(run(v, "y")[k], run(v, "x")[k]),
                        arrowprops={"arrowstyle": "->", "linestyle": style, "color": "black", "linewidth": 0.8})
            ax.plot([], [], color="black", linestyle=style, linewidth=0.8, label=label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    ax.set_title("Formation at t = " + ", ".join("%g" % round(run.t[_index(run, x)]) for x in times) + " s"
                 + (" (topology at the first)" if drawn else ""), fontsize=9, loc="left")
    _legend(ax)
    return ax.figure if own else ax


def fig_7_3(run):
    """S3's formation geometry and topology (Fig. 7.3), as outlines at four instants."""
    return formation(run)


def fig_7_4(run):
    """S3: upper and lower segment (Fig. 7.4): trajectories, |e| of the upper and of the lower
    segment, the lower segment's estimates of d = pd_dot - Vc."""
    fig, ax = _grid(2, 2, "Fig. 7.4: upper and lower segment with current (" + run.scenario + ")", width=12.0)
    _trajectories(ax[0], run)
    _panel_title(ax[0], "a", "trajectories")
    lower = [v for v in run.vehicles if run.role(v) == "ranges" or run.has(v, "d_hat_x")]
    upper = [v for v in run.vehicles if v not in lower]
    _series(ax[1], run, [(v, "e", v) for v in upper], "|e| (m)", log=True)
    _panel_title(ax[1], "b", "|e|, upper segment (log scale)")
    _series(ax[2], run, [(v, "e", v) for v in lower], "|e| (m)", log=True)
    _panel_title(ax[2], "c", "|e|, lower segment (log scale)")
    _series(ax[3], run, _north_east(run, lower, "d_hat"), "Estimate of d (m/s)")
    _panel_title(ax[3], "d", "estimates of pd_dot - Vc")
    return fig


def _trial(run, number, title):
    fig, ax = _grid(2, 2, "Fig. %s: %s (%s)" % (number, title, run.scenario), width=12.0)
    _trajectories(ax[0], run, believed=True)
    _panel_title(ax[0], "a", "trajectories, true (solid) and believed (dashed)")
    followers = run.followers()
    _series(ax[1], run, [(v, "e", v) for v in followers], "|e| (m)")
    _panel_title(ax[1], "b", "position error of the followers")
    _estimates_and_headings(ax, run, followers)
    return fig


def fig_7_5(run):
    """S4: the Lisbon trial with three MEDUSAs (Fig. 7.5)."""
    return _trial(run, "7.5", "trial with MEDUSAs in Lisbon")


def fig_7_6(run):
    """S5: the Lisbon trial with the SeaCat (Fig. 7.6)."""
    return _trial(run, "7.6", "trial with the SeaCat in Lisbon")


def fig_7_7(run):
    """S6: the leader's trajectory over the whole mission (Fig. 7.7)."""
    fig, ax = plt.subplots(figsize=(8.0, 6.5), constrained_layout=True)
    lead = run.vehicles[0]
    _trajectories(ax, run, vehicles=[lead], times=_default_times(run, 6))
    ax.set_title("Fig. 7.7: trajectory of %s for the complete mission (%s)" % (lead, run.scenario), fontsize=10, loc="left")
    return fig


def fig_7_8(run):
    """S6: the followers' errors along xB and yB (Fig. 7.8), true and as the filter believes
    them (e_hat), where the saw-tooth along xB shows."""
    followers = [v for v in run.followers() if run.has(v, "e_x")]
    fig, ax = _grid(len(followers), 2, "Fig. 7.8: trial with MEDUSAs in the Azores (" + run.scenario + ")", width=12.0,
                    height=2.6 * len(followers))
    for i, v in enumerate(followers):
        for j, axis in enumerate(("x", "y")):
            _series(ax[2 * i + j], run, [(v, "e_" + axis, "true e_" + axis, {"color": "C0"}),
                                         (v, "e_hat_" + axis, "believed e_" + axis, {"color": "C1", "linestyle": "--"})],
                    "Error along %sB (m)" % axis)
            _panel_title(ax[2 * i + j], chr(ord("a") + 2 * i + j), "%s: error along %sB" % (v, axis))
    return fig


FIGURES = {"7.1": fig_7_1, "7.2": fig_7_2, "7.3": fig_7_3, "7.4": fig_7_4, "7.5": fig_7_5, "7.6": fig_7_6,
           "7.7": fig_7_7, "7.8": fig_7_8}

# The thesis's figure of each built-in scenario (by its name).
DEFAULT_FIGURE = {"tt-lawnmower": "7.1", "upper-current": "7.2", "morph-5": "7.4", "lisbon-medusa": "7.5",
                  "lisbon-seacat": "7.6", "azores": "7.8"}


def figure(run, number=None):
    """The thesis-style figure `number` ("7.1".."7.8") of a run; by default the one of its
    scenario (S1 7.1, S2 7.2, S3 7.4, S4 7.5, S5 7.6, S6 7.8; 7.1 for others)."""
    run = load(run)
    if number is None:
        name = run.scenario.split("-improved")[0].split("-morph")[0]
        number = DEFAULT_FIGURE.get(run.scenario, DEFAULT_FIGURE.get(name, "7.1"))
    if number not in FIGURES:
        raise ValueError("figure = " + repr(number) + ": must be one of " + ", ".join(FIGURES))
    return FIGURES[number](run)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m shoal.plot", description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="a run folder (shoal simulate ... --out DIR) or its timeseries.csv")
    parser.add_argument("--figure", choices=sorted(FIGURES), help="the thesis's figure (default: the scenario's)")
    parser.add_argument("--formation", type=float, nargs="*", metavar="T",
                        help="instead: the formation's outlines at these times (s)")
    parser.add_argument("--out", help="image file (PNG, SVG or PDF by extension; default: <run>/figure-<N>.png)")
    args = parser.parse_args(argv)
    matplotlib.use("Agg")
    run = load(args.run)
    fig = formation(run, args.formation or None) if args.formation is not None else figure(run, args.figure)
    folder = args.run if os.path.isdir(args.run) else os.path.dirname(args.run)
    out = args.out or os.path.join(folder, "figure-%s.png" % ("formation" if args.formation is not None else
                                                              (args.figure or "default")))
    fig.savefig(out, dpi=150)
    print("wrote " + out)


if __name__ == "__main__":
    main()
