#!/usr/bin/python3
"""Balanced without refinement: a case (the dam break: cases/dambreak.yaml,
tests/cases/dambreak_14400.yaml) on NP ranks with the default decomposition
settings (imbalance checked every decomposition.rebalance_every steps) must
hold a 95th-percentile imbalance <= LIMIT in diagnostics.csv. Snapshots and
the final checkpoint are turned off (they do not change the balance).

    tests/imbalance_p95.py SPLITSPH_BINARY CASE_FILE NP LIMIT
"""
import csv, os, subprocess, sys, tempfile

if len(sys.argv) != 5:
    sys.exit(__doc__)
binary, case, np_, limit = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "run")
    cmd = ["mpirun", "--oversubscribe", "-np", np_, binary, "run", case,
           "--quiet", "--out", out, "--set", "output.snapshot_every=0", "--set", "output.checkpoint_at_end=false"]
    r = subprocess.run(cmd, timeout=1800)
    if r.returncode != 0:
        sys.exit(f"FAIL: exit {r.returncode}")
    im = sorted(float(row["imbalance"]) for row in csv.DictReader(open(os.path.join(out, "diagnostics.csv"))))
p95 = im[min(len(im) - 1, int(round(0.95 * (len(im) - 1))))]
print(f"{len(im)} rows: 95th-percentile imbalance {p95:.3f} (max {im[-1]:.3f}), limit {limit}")
sys.exit(0 if p95 <= limit else "FAIL")
