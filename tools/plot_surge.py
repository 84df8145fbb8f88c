#!/usr/bin/python3
"""Surge front of dam-break runs against Martin & Moyce (1952).

Plots Z/Z0 against t*sqrt(g/H0) from each run's probes/surge_front.csv
(written when output.probes.surge_front.enabled is true), with the n2 = 1
(square column) series of Martin & Moyce as markers, one marker per series.
Prints a Markdown table: Z/Z0 of each run at t* = 1, 1.5, 2, 2.5 (--at) and its
relative difference to the experiment, the experiment being the linear
interpolation of all n2 = 1 points pooled (points at the same t* averaged).

    /usr/bin/python3 tools/plot_surge.py out/dambreak /tmp/db225 -o surge.png \\
        [--labels "900 particles" "225 particles"] [--data data/martin_moyce_1952_surge.csv]

A run is labelled from its run.json: "<case>, <final_particles> particles"
("<initial> → <final> particles" and the refinement mode, epsilon and alpha
when it split particles; initial = final - (2^D - 1) (particles_split - particles_merged)).
"""
import argparse
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import runinfo  # noqa: E402
from runinfo import read_run_json, run_label  # noqa: E402

PROG = "plot_surge"
COLUMNS = ("time", "t_sqrt_g_over_H0", "Z", "Z_over_Z0")
DATA_COLUMNS = ("series", "n2", "a_in", "kind", "T_MM", "t_sqrt_g_over_a", "Z")
DEFAULT_DATA = Path(__file__).resolve().parent.parent / "data" / "martin_moyce_1952_surge.csv"
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">")


def fail(msg):
    sys.exit(f"{PROG}: error: {msg}")


def load_run(run_dir):
    """(t*, Z/Z0, run.json dict or None) of one run folder."""
    d = runinfo.run_dir(run_dir, fail)
    path = d / "probes" / "surge_front.csv"
    if not path.is_file():
        fail(f"{path}: missing (was output.probes.surge_front.enabled true in the case?)")
    try:
        data = np.genfromtxt(path, delimiter=",", names=True, ndmin=1)
    except ValueError as e:
        fail(f"{path}: cannot read: {e}")
    if data.dtype.names is None or not set(COLUMNS) <= set(data.dtype.names):
        fail(f"{path}: expected columns {','.join(COLUMNS)}, got {data.dtype.names}")
    if data.size == 0:
        fail(f"{path}: no rows")
    info = read_run_json(d, PROG)
    t = np.asarray(data["t_sqrt_g_over_H0"], dtype=float)
    z = np.asarray(data["Z_over_Z0"], dtype=float)
    order = np.argsort(t, kind="stable")
    return t[order], z[order], info


def check_square(run_dir, info):
    sf = (((info or {}).get("parameters") or {}).get("output") or {}).get("probes", {}).get("surge_front", {})
    z0, h0 = sf.get("Z0"), sf.get("H0")
    if z0 is not None and h0 is not None and not math.isclose(z0, h0, rel_tol=1e-6):
        print(f"{PROG}: warning: {run_dir}: Z0 = {z0} != H0 = {h0}; the n2 = 1 data are for a square column",
              file=sys.stderr)


def load_data(path):
    """{series: (t*, Z)} of the n2 = 1 rows of the Martin & Moyce file."""
    p = Path(path)
    if not p.is_file():
        fail(f"{p}: experimental data file not found (--data)")
    with p.open(newline="") as f:
        rows = [r for r in csv.reader(line for line in f if line.strip() and not line.lstrip().startswith("#"))]
    if not rows or tuple(c.strip() for c in rows[0]) != DATA_COLUMNS:
        fail(f"{p}: expected header {','.join(DATA_COLUMNS)}, got {rows[0] if rows else 'nothing'}")
    series = {}
    for lineno, r in enumerate(rows[1:], start=2):
        if len(r) != len(DATA_COLUMNS):
            fail(f"{p}: data row {lineno}: {len(r)} fields, expected {len(DATA_COLUMNS)}")
        rec = dict(zip(DATA_COLUMNS, (c.strip() for c in r)))
        try:
            n2, t, z = float(rec["n2"]), float(rec["t_sqrt_g_over_a"]), float(rec["Z"])
        except ValueError:
            fail(f"{p}: data row {lineno}: n2, t_sqrt_g_over_a and Z must be numbers: {r}")
        if n2 == 1:
            series.setdefault(rec["series"], []).append((t, z))
    if not series:
        fail(f"{p}: no n2 = 1 rows")
    return {s: tuple(np.array(c) for c in zip(*sorted(pts))) for s, pts in series.items()}


def pooled(series):
    """All points of all series, sorted by t*, equal t* averaged."""
    t = np.concatenate([v[0] for v in series.values()])
    z = np.concatenate([v[1] for v in series.values()])
    tu, inv = np.unique(t, return_inverse=True)
    zu = np.bincount(inv, weights=z) / np.bincount(inv)
    return tu, zu


def interp(t, z, at):
    """Linear interpolation, NaN outside [t[0], t[-1]]."""
    return np.interp(at, t, z, left=np.nan, right=np.nan)


def fmt(v, nd=3):
    return "–" if not np.isfinite(v) else f"{v:.{nd}f}"


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="output folder of a run (with probes/surge_front.csv)")
    ap.add_argument("-o", "--output", required=True, metavar="PNG", help="figure to write")
    ap.add_argument("--labels", nargs="+", metavar="LABEL", help="one legend label per run (default from run.json)")
    ap.add_argument("--data", default=str(DEFAULT_DATA), metavar="CSV",
                    help="Martin & Moyce data file (default: the repository's data/martin_moyce_1952_surge.csv)")
    ap.add_argument("--no-data", action="store_true", help="leave the experiment out (no markers, no differences)")
    ap.add_argument("--at", nargs="+", type=float, default=[1.0, 1.5, 2.0, 2.5], metavar="T",
                    help="t* = t sqrt(g/H0) of the printed table (default 1 1.5 2 2.5)")
    ap.add_argument("--xlim", nargs=2, type=float, default=[0.0, 3.0], metavar=("MIN", "MAX"))
    ap.add_argument("--ylim", nargs=2, type=float, default=[1.0, 5.0], metavar=("MIN", "MAX"))
    ap.add_argument("--title", default="Surge front: dam break against Martin & Moyce (1952), n² = 1")
    args = ap.parse_args()
    if args.labels is not None and len(args.labels) != len(args.runs):
        ap.error(f"--labels: {len(args.labels)} labels for {len(args.runs)} runs")

    runs = []
    for i, r in enumerate(args.runs):
        t, z, info = load_run(r)
        check_square(r, info)
        runs.append((args.labels[i] if args.labels else run_label(r, info), t, z))
    series = None if args.no_data else load_data(args.data)

    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    for label, t, z in runs:
        ax.plot(t, z, lw=1.8, label=label)
    if series:
        for k, (name, (t, z)) in enumerate(sorted(series.items())):
            ax.plot(t, z, ls="none", marker=MARKERS[k % len(MARKERS)], ms=5, mfc="none", mec="0.2",
                    label=f"Martin & Moyce: {name.replace('MM_n2_1_', '')}")
    ax.set_xlim(*args.xlim)
    ax.set_ylim(*args.ylim)
    ax.set_xlabel(r"$t\,\sqrt{g/H_0}$")
    ax.set_ylabel(r"$Z/Z_0$")
    ax.set_title(args.title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    try:
        fig.savefig(args.output, dpi=130)
    except OSError as e:
        fail(f"{args.output}: cannot write: {e}")

    # Table (Markdown) for docs/validation/dambreak.md.
    at = np.asarray(args.at, dtype=float)
    head = "| run | " + " | ".join(f"t* = {a:g}" for a in at) + " |"
    print(head)
    print("|---" * (len(at) + 1) + "|")
    exp = None
    if series:
        te, ze = pooled(series)
        exp = interp(te, ze, at)
        print(f"| Martin & Moyce, n² = 1 ({len(te)} points pooled) | " + " | ".join(fmt(v, 2) for v in exp) + " |")
    for label, t, z in runs:
        zs = interp(t, z, at)
        cells = []
        for k, v in enumerate(zs):
            c = fmt(v)
            if exp is not None and np.isfinite(v) and np.isfinite(exp[k]):
                c += f" ({100.0 * (v - exp[k]) / exp[k]:+.1f}%)"
            cells.append(c)
        print(f"| {label} | " + " | ".join(cells) + " |")
    if exp is not None:
        print("Z/Z0; in brackets the difference to the experiment, (run - exp)/exp.")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
