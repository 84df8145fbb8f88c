#!/usr/bin/env python3
"""Plot a scaling series written by bench/scaling.sh.

    tools/plot_scaling.py SCALING.csv [-o PNG]

Three panels: time per step against ranks, the parallel efficiency (strong:
T(1) / (P T(P)); weak: T(1) / T(P)), and the per-phase shares of the step
time (pair loops, neighbour search, halo and ghosts, migration, rebalance,
refine, integration, output), one bar per run. One line per refinement
setting (off / on).
"""
import argparse
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PHASES = ["pair_loops", "neighbour_search", "halo_and_ghosts", "migration", "rebalance", "refine_phase",
          "integration", "output"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", default=None, help="PNG (default: the CSV's name with .png)")
    a = ap.parse_args()
    try:
        with open(a.csv) as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        ap.error(f"{a.csv}: {e.strerror}")
    if not rows:
        ap.error(f"{a.csv}: no rows")
    missing = [k for k in ["mode", "refine", "ranks", "seconds_per_step", "efficiency"] + PHASES if k not in rows[0]]
    if missing:
        ap.error(f"{a.csv}: not a bench/scaling.sh CSV (missing {', '.join(missing)})")
    mode = rows[0]["mode"]
    out = a.output or os.path.splitext(a.csv)[0] + ".png"
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.6), constrained_layout=True)
    settings = list(dict.fromkeys(r["refine"] for r in rows))
    for rf in settings:
        rs = [r for r in rows if r["refine"] == rf]
        p = [int(r["ranks"]) for r in rs]
        t = [float(r["seconds_per_step"]) for r in rs]
        e = [float(r["efficiency"]) for r in rs]
        axes[0].plot(p, t, marker="o", label=f"refinement {rf}")
        axes[1].plot(p, e, marker="o", label=f"refinement {rf}")
    axes[0].set_xlabel("ranks")
    axes[0].set_ylabel("time per step [s]")
    axes[0].set_title(f"{mode} scaling: time per step", fontsize=10)
    axes[1].set_xlabel("ranks")
    axes[1].set_ylabel("efficiency")
    axes[1].set_ylim(0, 1.1)
    axes[1].axhline(1, color="0.6", lw=0.8)
    axes[1].set_title("strong: T(1) / (P T(P))" if mode == "strong" else "weak: T(1) / T(P)", fontsize=10)
    labels = [f"{r['refine']}, {r['ranks']}" for r in rows]
    bottom = np.zeros(len(rows))
    for ph in PHASES:
        v = np.array([float(r[ph]) for r in rows])
        axes[2].bar(labels, v, bottom=bottom, label=ph.replace("_phase", ""))
        bottom += v
    axes[2].set_ylabel("share of the step time")
    axes[2].set_xlabel("refinement, ranks")
    axes[2].set_title("per phase (max over ranks)", fontsize=10)
    axes[2].legend(fontsize=7, loc="lower right")
    for ax in axes[:2]:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_xticks(sorted({int(r["ranks"]) for r in rows}))
    fig.savefig(out, dpi=130)
    print(f"plot_scaling: wrote {out}")


if __name__ == "__main__":
    main()
