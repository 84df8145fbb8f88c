#!/usr/bin/env bash
# Merging inside water at rest creates no flow: the tank at rest with its
# middle third split at the first step (zone criterion), run to 0.5 s
# (tests/cases/hydrostatic_merge.yaml); then continued from its checkpoint
# with the zone moved out of the tank and merging on, to 1.5 s (--set: the
# zone and the end are what the restart changes): every group of four
# merges back (the original 1600 particles, each with its own id), and the
# largest speed stays below 1% of sqrt(g H) at every diagnostics row after
# the restart (measured: 0.57% in the 0.1 s after the merge, 0.20% after it;
# 0.60% while refined, at this alpha_Pi = 0.5).
# Usage: merge_tank.sh SPLITSPH SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
case_file=$src/tests/cases/hydrostatic_merge.yaml
"$bin" run "$case_file" --quiet --out "$out"
"$bin" run "$case_file" --quiet --out "$out" --set time.end=1.5 \
  --set "refinement.zones=[{lower: [2, 2], upper: [3, 3]}]" --restart latest
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
run = json.load(open(f"{out}/run.json"))
split, merged, final = run["particles_split"], run["particles_merged"], run["final_particles"]
print(f"merge_tank: {split} split, {merged} merged, {final} particles at the end")
if split < 500 or merged != split or final != 1600:
    sys.exit("FAIL: every split group must merge back to the original 1600 particles")
PY
/usr/bin/python3 "$src/tests/max_speed_check.py" "$out" 0.5 "merge_tank (after the restart)"
