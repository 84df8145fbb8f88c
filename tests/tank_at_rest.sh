#!/usr/bin/env bash
# A tank at rest against the criteria of issue 8: after 0.5 s the largest
# speed stays below 1% of sqrt(g H) at every diagnostics row, and at the end
# every particle below the three surface layers has |p - rho0 g (H - y)| <=
# 2% of rho0 g H (y the last axis: z in 3D); no wall crossing; at least
# MIN_STEPS steps.
#   cases/tank_at_rest_long.yaml (MIN_STEPS 100000): measured 2.2e-4 sqrt(gH), 0.14%;
#   cases/tank_at_rest_3d.yaml (MIN_STEPS 9000): measured 5.4e-5 sqrt(gH), 1.66%.
# Usage: tank_at_rest.sh SPLITSPH SOURCE_DIR CASE_FILE MIN_STEPS
set -euo pipefail
bin=$1
src=$2
case_file=$3
min_steps=$4
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" run "$case_file" --quiet --threads 2 --out "$out"
/usr/bin/python3 - "$out" "$min_steps" <<'PY'
import json, sys
out, min_steps = sys.argv[1], int(sys.argv[2])
run = json.load(open(f"{out}/run.json"))
assert run["steps"] >= min_steps, f"only {run['steps']} steps"
assert run["wall_crossings"] == 0, run["wall_crossings"]
print(f"{run['case']}: {run['steps']} steps")
PY
/usr/bin/python3 "$src/tests/max_speed_check.py" "$out" 0.5 "$(basename "$case_file" .yaml)"
last=$(ls "$out"/snapshots/snapshot_*.h5 | tail -1)
/usr/bin/python3 "$src/tools/check_hydrostatic.py" "$last" --fail-above 0.02
