#!/usr/bin/env bash
# The 3D tank at rest (cases/tank_at_rest_3d.yaml, 8000 particles, 2 s, about
# 9800 steps) against the 2D tank's criteria: after 0.5 s the largest speed
# stays below 1% of sqrt(g H) at every diagnostics row, and at the end every
# particle below the three surface layers has |p - rho0 g (H - z)| <= 2% of
# rho0 g H (measured: 1.66e-2, speeds below 5.4e-5 sqrt(gH)); no wall crossing.
# Usage: tank_at_rest_3d.sh SPLITSPH SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" run "$src/cases/tank_at_rest_3d.yaml" --quiet --threads 2 --out "$out"
/usr/bin/python3 - "$out" <<'PY'
import csv, json, math, sys
out = sys.argv[1]
run = json.load(open(f"{out}/run.json"))
assert run["parameters"]["dimension"] == 3
assert run["wall_crossings"] == 0, run["wall_crossings"]
lim = 0.01 * math.sqrt(9.81 * 0.5)
worst = 0.0
with open(f"{out}/diagnostics.csv") as f:
    for row in csv.DictReader(f):
        if float(row["time"]) > 0.5:
            worst = max(worst, float(row["max_speed"]))
print(f"tank_at_rest_3d: {run['steps']} steps, largest speed after 0.5 s {worst / math.sqrt(9.81 * 0.5):.3g} sqrt(gH)")
if worst >= lim:
    sys.exit(f"FAIL: largest speed {worst} m/s >= 1% of sqrt(gH) = {lim} m/s")
PY
last=$(ls "$out"/snapshots/snapshot_*.h5 | tail -1)
/usr/bin/python3 "$src/tools/check_hydrostatic.py" "$last" --fail-above 0.02
