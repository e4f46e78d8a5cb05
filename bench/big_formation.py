#!/usr/bin/env python3
"""Writes the big-formation scenario of issue 20, part 8: COPIES copies of S3's five vehicles.

The vehicles are S3's as `shoal simulate S3 --print-scenario` writes them (gains, models,
observers, offsets, relays). Copy k's names get the prefix `c<k>_` (`c007_v2`), its `follows`
and `relay` name the vehicles of the same copy, and its starts are S3's shifted by a grid
step: copies are laid out COLUMNS to a row, rows `--north-step` metres apart (centred on S3's
starts), columns `--east-step` metres apart towards the West (behind the mission's start, which
heads East). The default steps, 7 m and 9.75 m, keep every two starts at least 3 m apart (the
MEDUSA is 1.6 m long); the script prints the smallest separation on standard error.

The scenario format has one mission for all leaders, so every copy's leader tracks the same
lawnmower and the copies converge onto one another after the start-up transient. Vehicles do
not interact in the simulation (no collisions, each copy's messages stay in the copy), so the
work of the run is that of COPIES independent S3 formations.

Usage (from the repository root, after building):

    python3 bench/big_formation.py --shoal build/bin/shoal --copies 200 > /tmp/big.yaml
    /usr/bin/time -v build/bin/shoal simulate /tmp/big.yaml --out /tmp/big

Needs PyYAML (Debian python3-yaml).
"""

import argparse
import math
import subprocess
import sys

import yaml


class NoAliases(yaml.SafeDumper):
    """Writes shared values out each time (no &id anchors)."""

    def ignore_aliases(self, data):
        return True


def min_separation(points):
    """The smallest distance between two of `points`, by 4 m cells."""
    cells = {}
    for i, (x, y) in enumerate(points):
        cells.setdefault((math.floor(x / 4), math.floor(y / 4)), []).append(i)
    best = math.inf
    for (cx, cy), members in cells.items():
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for i in members:
                    for j in cells.get((cx + dx, cy + dy), []):
                        if i < j:
                            best = min(best, math.dist(points[i], points[j]))
    return best


def make_scenario(s3, copies, columns, north_step, east_step):
    vehicles = []
    rows = (copies + columns - 1) // columns
    for k in range(copies):
        prefix = "c%03d_" % k
        north = north_step * (k // columns - (rows - 1) / 2.0)
        east = -east_step * (k % columns)
        for v in s3["vehicles"]:
            c = dict(v)
            c["name"] = prefix + v["name"]
            if "follows" in c:
                follows = c["follows"]
                c["follows"] = [prefix + f for f in follows] if isinstance(follows, list) else prefix + follows
            if c.get("relay"):
                c["relay"] = prefix + c["relay"]
            initial = dict(c["initial"])
            initial["x"] = initial["x"] + north
            initial["y"] = initial["y"] + east
            c["initial"] = initial
            vehicles.append(c)
    out = dict(s3)
    out["name"] = "%s-x%d" % (s3["name"], copies)
    out["title"] = "%d copies of S3's five vehicles (issue 20, part 8)" % copies
    out["description"] = ("bench/big_formation.py: S3's vehicles %d times, the copies' starts on a grid of "
                          "%d columns, %g m apart North and %g m West" % (copies, columns, north_step, east_step))
    out["vehicles"] = vehicles
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--shoal", default="build/bin/shoal", help="the shoal binary (default build/bin/shoal)")
    parser.add_argument("--copies", type=int, default=200, help="copies of S3's five vehicles (default 200)")
    parser.add_argument("--columns", type=int, default=20, help="copies per grid row (default 20)")
    parser.add_argument("--north-step", type=float, default=7.0, help="between rows of copies (m, default 7)")
    parser.add_argument("--east-step", type=float, default=9.75, help="between columns of copies (m, default 9.75)")
    args = parser.parse_args()
    if args.copies < 1 or args.columns < 1 or not args.north_step > 0 or not args.east_step > 0:
        parser.error("--copies and --columns must be >= 1, the steps > 0")
    text = subprocess.run([args.shoal, "simulate", "S3", "--print-scenario"], check=True,
                          capture_output=True, text=True).stdout
    s3 = yaml.safe_load(text)
    scenario = make_scenario(s3, args.copies, args.columns, args.north_step, args.east_step)
    starts = [(v["initial"]["x"], v["initial"]["y"]) for v in scenario["vehicles"]]
    sys.stderr.write("big_formation.py: %d vehicles, smallest distance between two starts %.3g m\n"
                     % (len(starts), min_separation(starts)))
    sys.stdout.write("# Written by bench/big_formation.py --copies %d --columns %d --north-step %g --east-step %g\n"
                     % (args.copies, args.columns, args.north_step, args.east_step))
    yaml.dump(scenario, sys.stdout, Dumper=NoAliases, sort_keys=False, default_flow_style=None, width=1000)


if __name__ == "__main__":
    main()
