#!/usr/bin/env bash
# Regenerates the figures in docs/figures/ from the built tool (run `make` first).
set -euo pipefail
cd "$(dirname "$0")/../.."
shoal=build/bin/shoal
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
$shoal simulate S1 --out "$tmp/S1" > /dev/null
cp "$tmp/S1/tracking.svg" docs/figures/S1-tracking.svg
for s in S2 S3; do
  $shoal simulate $s --out "$tmp/$s" > /dev/null
  cp "$tmp/$s/formation.svg" docs/figures/$s-formation.svg
done
# S2 with each formation strategy of Sec. 5.1.1, and strategy 3 without the segment-change
# handling of Sec. 5.1.2.
for st in strategy-1 strategy-2 strategy-3; do
  $shoal simulate S2 --out "$tmp/$st" --set "vehicles[1].strategy=$st" --set "vehicles[2].strategy=$st" \
    --set "title=S2 with $st" > /dev/null
  cp "$tmp/$st/formation.svg" docs/figures/S2-$st.svg
done
$shoal simulate S2 --out "$tmp/raw" --set "vehicles[1].avoid_discontinuities=false" \
  --set "vehicles[2].avoid_discontinuities=false" --set "title=S2, strategy 3 without Sec. 5.1.2" > /dev/null
cp "$tmp/raw/formation.svg" docs/figures/S2-strategy-3-raw.svg
# The sea trial S4 as flown and with shoal's improvements (docs/realism.md).
for s in S4 S4-improved; do
  $shoal simulate $s --out "$tmp/$s" > /dev/null
  cp "$tmp/$s/trial.svg" docs/figures/$s-trial.svg
done
# Geometry (docs/geometry.md): S3's closest approaches and localisation conditioning, and S3 with
# the range-only targets 0.8 m off the baseline, where the range circles become nearly tangent.
$shoal geometry S3 --out "$tmp/geo" > /dev/null
cp "$tmp/geo/closest_approaches.svg" docs/figures/S3-closest-approaches.svg
cp "$tmp/geo/conditioning.svg" docs/figures/S3-conditioning.svg
$shoal geometry S3 --no-certify --set 'vehicles[3].target_M=[0, -0.8]' --set 'vehicles[4].target_M=[0, 0.8]' \
  --set "title=S3, range-only targets 0.8 m off the baseline" --out "$tmp/geo-weak" > /dev/null
cp "$tmp/geo-weak/conditioning.svg" docs/figures/S3-conditioning-weak.svg
# Thesis-style figures with matplotlib (shoal.plot, docs/python.md): Figs. 7.1 and 7.4 and the
# formation as outlines.
PYTHONPATH=build/python MPLBACKEND=Agg /usr/bin/python3 - <<'PY'
import shoal, shoal.plot
s1, s3 = shoal.simulate("S1"), shoal.simulate("S3")
shoal.plot.figure(s1).savefig("docs/figures/S1-fig-7.1.png", dpi=90)
shoal.plot.figure(s3).savefig("docs/figures/S3-fig-7.4.png", dpi=90)
shoal.plot.formation(s3, times=[60, 150, 250]).savefig("docs/figures/S3-formation-outlines.png", dpi=90)
PY
echo "figures written to docs/figures/"
