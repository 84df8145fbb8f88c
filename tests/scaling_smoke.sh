#!/usr/bin/env bash
# The scaling tools run end to end in 3D at a tiny size (not a timing):
# bench/scaling.sh --dimension 3, weak and strong, refinement on and off, 1
# and 2 ranks, writes its CSV (4 rows: 2 refinement modes x 2 rank counts,
# the weak series with twice the particles on 2 ranks) and its plot; and
# bench_partition reads a 3D snapshot and partitions it for 4 and 16 ranks.
# Usage: scaling_smoke.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1
build=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for mode in weak strong; do
  bash "$src/bench/scaling.sh" --mode $mode --dimension 3 --ranks "1 2" --dx 1.666667 --steps 5 --repeat 1 \
    --build "$build" --out "$out" > "$out/$mode.txt"
  test -s "$out/scaling_$mode.png"
  /usr/bin/python3 - "$out/scaling_$mode.csv" $mode <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 4, rows
by = {(r["refine"], r["ranks"]): r for r in rows}
for rf in ("off", "on"):
    n1, n2 = int(by[(rf, "1")]["particles_start"]), int(by[(rf, "2")]["particles_start"])
    assert rows[0]["dimension"] == "3"
    assert n1 == 1350, n1
    assert n2 == (2 * n1 if sys.argv[2] == "weak" else n1), (sys.argv[2], n1, n2)
    assert 0 < float(by[(rf, "2")]["efficiency"]) < 10
assert int(by[("on", "1")]["particles_end"]) > int(by[("on", "1")]["particles_start"])  # the zone split
print(sys.argv[2], "ok:", [(r["refine"], r["ranks"], r["particles_start"], r["particles_end"]) for r in rows])
PY
done
"$build/splitsph" run "$src/cases/dambreak_3d.yaml" --quiet --set resolution.dx=1.666667 --set time.max_steps=20 \
  --set output.snapshot_every=100 --out "$out/snap"
"$build/bench/bench_partition" "$out/snap/snapshots/snapshot_000001.h5" --lower 0,0,0 --upper 150,10,60 \
  --block-cells 1 --ranks 4,16 | tee "$out/partition.txt"
grep -q "METIS" "$out/partition.txt"
