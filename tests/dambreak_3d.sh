#!/usr/bin/env bash
# The 3D dam break (cases/dambreak_3d.yaml: the 25 m column as a box 10 m
# across a channel with free-slip side walls, 10,800 particles) against
# Martin & Moyce (n^2 = 1) and against the 2D run at the same spacing
# (cases/dambreak.yaml, 900 particles): at t* = 1, 1.5, 2, 2.5 the front Z/Z0
# must be ahead of the experiment by 0 to 15% (the band of the 2D test,
# tests/test_physics.cpp) and within 3% of the 2D front (free-slip sides: the
# flow is the 2D one extruded). Measured: +8.6, +5.8, +3.6, +2.7% against the
# experiment, +1.2, +1.3, +0.7, +1.1% against 2D; no wall crossing.
# Usage: dambreak_3d.sh SPLITSPH SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
sets=(--set output.snapshot_every=0 --set time.end=4.1)  # t* = 2.57
"$bin" run "$src/cases/dambreak_3d.yaml" --quiet --threads 2 --out "$out/3d" "${sets[@]}"
"$bin" run "$src/cases/dambreak.yaml" --quiet --out "$out/2d" "${sets[@]}"
/usr/bin/python3 - "$out" "$src/data/martin_moyce_1952_surge.csv" <<'PY'
import csv, json, sys
import numpy as np
out, data = sys.argv[1:3]
run = json.load(open(f"{out}/3d/run.json"))
assert run["parameters"]["dimension"] == 3 and run["final_particles"] == 10800, run["final_particles"]
assert run["wall_crossings"] == 0, run["wall_crossings"]
def front(d):
    r = list(csv.DictReader(open(f"{d}/probes/surge_front.csv")))
    return np.array([float(x["t_sqrt_g_over_H0"]) for x in r]), np.array([float(x["Z_over_Z0"]) for x in r])
t3, z3 = front(f"{out}/3d")
t2, z2 = front(f"{out}/2d")
pts = {}
for row in csv.reader(l for l in open(data) if l.startswith("MM_n2_1")):
    pts.setdefault(float(row[5]), []).append(float(row[6]))
et = np.array(sorted(pts)); ez = np.array([np.mean(pts[t]) for t in et])
bad = []
for t in (1.0, 1.5, 2.0, 2.5):
    a, b, e = np.interp(t, t3, z3), np.interp(t, t2, z2), np.interp(t, et, ez)
    print(f"t* = {t}: 3D {a:.3f} ({(a - e) / e:+.1%} vs experiment), 2D {b:.3f} ({(a - b) / b:+.1%} 3D vs 2D)")
    if not 0 <= (a - e) / e <= 0.15: bad.append(f"t* {t}: 3D {a:.3f} outside 0..15% ahead of {e:.3f}")
    if abs(a - b) / b > 0.03: bad.append(f"t* {t}: 3D {a:.3f} vs 2D {b:.3f}: more than 3% apart")
if bad: sys.exit("FAIL: " + "; ".join(bad))
PY
