#!/usr/bin/python3
"""Open sides let particles go: the dam break in a tank cut short at x = 40 m
with an open right side (tests/cases/dambreak_open_outflow.yaml). Particles
that cross x = 40 are removed and counted;
checks, for every diagnostics row, particles + particles_left = initial count
and mass + mass_left = initial mass to round-off (1e-12 relative), and that
run.json agrees and some particles did leave.

    tests/open_outflow.py SPLITSPH_BINARY SOURCE_DIR NP
"""
import csv, json, os, subprocess, sys, tempfile

binary, src, np_ = sys.argv[1], sys.argv[2], sys.argv[3]
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "open")
    cmd = ["mpirun", "--oversubscribe", "-np", np_, binary, "run",
           os.path.join(src, "tests/cases/dambreak_open_outflow.yaml"), "--quiet", "--out", out]
    r = subprocess.run(cmd, timeout=300)
    if r.returncode != 0:
        sys.exit(f"FAIL: exit {r.returncode}")
    rows = list(csv.DictReader(open(os.path.join(out, "diagnostics.csv"))))
    n0, m0 = float(rows[0]["particles"]), float(rows[0]["mass"])
    worst = 0.0
    for row in rows:
        if float(row["particles"]) + float(row["particles_left"]) != n0:
            sys.exit(f"FAIL: step {row['step']}: particles {row['particles']} + left {row['particles_left']} != {n0}")
        worst = max(worst, abs(float(row["mass"]) + float(row["mass_left"]) - m0) / m0)
    run = json.load(open(os.path.join(out, "run.json")))
    left = run["particles_left"]
    print(f"particles left {left} of {n0:.0f}, mass left {run['mass_left']:.6g} of {m0:.6g}, "
          f"worst |mass + mass_left - m0| / m0 = {worst:.2e}")
    if left <= 0 or left != float(rows[-1]["particles_left"]) or run["final_particles"] + left != n0:
        sys.exit("FAIL: run.json particles_left / final_particles")
    if worst > 1e-12:
        sys.exit("FAIL: mass not booked to round-off")
print("PASS")
