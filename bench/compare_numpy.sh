#!/bin/sh
# Issue 20: `shoal simulate S1` against bench/numpy_s1.py (the same equations in NumPy), both
# whole process, interleaved in one run: median wall times, their ratio and the trajectories'
# agreement. Usage: bench/compare_numpy.sh [path/to/shoal] (default build/bin/shoal).
set -eu
here=$(dirname "$0")
exec /usr/bin/python3 "$here/numpy_s1.py" --compare "${1:-build/bin/shoal}" --runs "${SHOAL_RUNS:-5}" "${NUMPY_RUNS:-3}"
