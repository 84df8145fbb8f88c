#!/usr/bin/env bash
# A tank at rest against the criteria of docs/validation/hydrostatic.md: after 0.5 s the largest
# speed stays below 1% of sqrt(g H) at every diagnostics row, and at the end
# every particle below the three surface layers has |p - rho0 g (H - y)| <=
# 2% of rho0 g H (y the last axis: z in 3D); no wall crossing; at least
# MIN_STEPS steps; at least MIN_PARTICLES particles at the end (default 0;
# for a refined case: the zone was split).
#   cases/tank_at_rest_long.yaml (refined middle third; MIN_STEPS 100000,
#     MIN_PARTICLES 3000): measured 146,711 steps, 5.0e-3 sqrt(gH), 0.43%;
#   cases/tank_at_rest_3d.yaml (MIN_STEPS 9000): measured 5.4e-5 sqrt(gH), 1.66%.
# Usage: tank_at_rest.sh SPLITSPH SOURCE_DIR CASE_FILE MIN_STEPS [MIN_PARTICLES]
set -euo pipefail
bin=$1
src=$2
case_file=$3
min_steps=$4
min_particles=${5:-0}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" run "$case_file" --quiet --threads 2 --out "$out"
/usr/bin/python3 - "$out" "$min_steps" "$min_particles" <<'PY'
import json, sys
out, min_steps, min_particles = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
run = json.load(open(f"{out}/run.json"))
assert run["steps"] >= min_steps, f"only {run['steps']} steps"
assert run["wall_crossings"] == 0, run["wall_crossings"]
assert run["final_particles"] >= min_particles, f"only {run['final_particles']} particles: the zone was not split"
print(f"{run['case']}: {run['steps']} steps, {run['final_particles']} particles")
PY
/usr/bin/python3 "$src/tests/max_speed_check.py" "$out" 0.5 "$(basename "$case_file" .yaml)"
last=$(ls "$out"/snapshots/snapshot_*.h5 | tail -1)
/usr/bin/python3 "$src/tools/check_hydrostatic.py" "$last" --fail-above 0.02
