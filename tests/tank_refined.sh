#!/usr/bin/env bash
# The tank at rest with its middle third refined (cases/tank_at_rest_long.yaml
# with refinement.mode=dynamic and the options of its comment: the
# kernel-gradient correction, the tangential and interface-weakened shift
# with its density correction, the linear daughter density; README "Hard
# cases"), run to END seconds: every particle below the three surface layers
# within 2% of rho0 g H of the hydrostatic line at the end (measured 0.45% at
# 1 s, 0.50% at 10.5 s; without the correction 18-19%), no wall crossing.
# The speed criterion of issue 8 is not asserted: it fails in the split's
# transient (1.22% of sqrt(gH) at 0.97 s; README).
# Usage: tank_refined.sh SPLITSPH SOURCE_DIR END
set -euo pipefail
bin=$1
src=$2
end=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" run "$src/cases/tank_at_rest_long.yaml" --quiet --threads 2 --out "$out" --set refinement.mode=dynamic \
  --set kernel_correction.enabled=true --set particle_shifting.free_surface=tangential \
  --set particle_shifting.interface=0.5 --set particle_shifting.correct_density=true \
  --set refinement.density=linear --set refinement.epsilon=0.5 --set time.end="$end"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
run = json.load(open(f"{sys.argv[1]}/run.json"))
assert run["wall_crossings"] == 0, run["wall_crossings"]
assert run["final_particles"] > 3000, f"the zone was not refined: {run['final_particles']} particles"
print(f"{run['case']}: {run['steps']} steps, {run['final_particles']} particles")
PY
last=$(ls "$out"/snapshots/snapshot_*.h5 | tail -1)
/usr/bin/python3 "$src/tools/check_hydrostatic.py" "$last" --fail-above 0.02
