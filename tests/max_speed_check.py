#!/usr/bin/env python3
"""The largest speed of a tank at rest stays below 1% of sqrt(g H).

    tests/max_speed_check.py RUN_DIR AFTER LABEL [--H 0.5]

Reads RUN_DIR/diagnostics.csv; over every row with time > AFTER [s], the
largest max_speed must be below 0.01 sqrt(g H) (g = 9.81). Prints the figure
(as a fraction of sqrt(g H)) after LABEL; exits 1 when it is not below.
"""
import argparse
import csv
import math
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("after", type=float)
    ap.add_argument("label")
    ap.add_argument("--H", type=float, default=0.5, help="water depth [m] (default 0.5)")
    a = ap.parse_args()
    scale = math.sqrt(9.81 * a.H)
    worst = 0.0
    with open(f"{a.run_dir}/diagnostics.csv") as f:
        for row in csv.DictReader(f):
            if float(row["time"]) > a.after:
                worst = max(worst, float(row["max_speed"]))
    print(f"{a.label}: largest speed after {a.after:g} s {worst / scale:.3g} sqrt(gH)")
    if worst >= 0.01 * scale:
        sys.exit(f"FAIL: largest speed {worst} m/s >= 1% of sqrt(gH) = {0.01 * scale} m/s")


if __name__ == "__main__":
    main()
