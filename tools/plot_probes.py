#!/usr/bin/python3
"""Point probes against time for one or more runs.

Reads each run's probes/points.csv (written when the case lists
output.probes.points: columns `time`, then per probe `<name>_p, <name>_vx,
<name>_vy, <name>_n`) and draws one panel per probe with the runs overlaid:
pressure by default, or a velocity component (--field vx|vy|vz; vz in 3D). Rows where a
probe's support held no fluid particle (`<name>_n` = 0, written as p = v = 0)
are left as gaps, so "no water here" does not read as "zero pressure".

    /usr/bin/python3 tools/plot_probes.py out/reference /tmp/ref_fine -o probes.png \\
        [--probes floor,wall] [--field p|vx|vy|vz] [--labels coarse fine] [--tmax 2]

A run is labelled from its run.json ("<case>, <final_particles> particles";
"<initial> → <final>" and the refinement mode, epsilon and alpha when it split
particles) unless --labels.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import runinfo  # noqa: E402
from runinfo import read_run_json, run_label  # noqa: E402

PROG = "plot_probes"
FIELDS = {"p": ("pressure", "p [Pa]"), "vx": ("velocity x", "v_x [m/s]"), "vy": ("velocity y", "v_y [m/s]"),
          "vz": ("velocity z", "v_z [m/s]")}
SUFFIXES_2D = ["_p", "_vx", "_vy", "_n"]
SUFFIXES_3D = ["_p", "_vx", "_vy", "_vz", "_n"]


def fail(msg):
    sys.exit(f"{PROG}: error: {msg}")


def load_run(run_dir):
    """(time, {name: {field: values}} in the file's order, run.json or None) of one run folder."""
    d = runinfo.run_dir(run_dir, fail)
    path = d / "probes" / "points.csv"
    if not path.is_file():
        fail(f"{path}: missing (does the case list output.probes.points?)")
    with path.open(newline="") as f:
        header = [c.strip() for c in next(csv.reader(f), [])]
    # 3D files have <name>_vz before <name>_n.
    SUFFIXES = SUFFIXES_3D if len(header) > 4 and header[4].endswith("_vz") else SUFFIXES_2D
    if not header or header[0] != "time" or (len(header) - 1) % len(SUFFIXES) != 0 or len(header) < 5:
        fail(f"{path}: expected columns time,<name>_p,<name>_vx,<name>_vy[,<name>_vz],<name>_n,..., got {header}")
    names = []
    for k in range(1, len(header), len(SUFFIXES)):
        group = header[k:k + len(SUFFIXES)]
        name = group[0][:-len("_p")] if group[0].endswith("_p") else None
        if name is None or group != [name + s for s in SUFFIXES]:
            fail(f"{path}: columns {group} are not <name>{', <name>'.join(SUFFIXES)}")
        names.append(name)
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        fail(f"{path}: cannot read: {e}")
    if data.shape[0] == 0:
        fail(f"{path}: no rows")
    if data.shape[1] != len(header):
        fail(f"{path}: {data.shape[1]} values per row, {len(header)} columns in the header")
    probes = {}
    for i, name in enumerate(names):
        c = 1 + len(SUFFIXES) * i
        probes[name] = {s[1:]: data[:, c + k] for k, s in enumerate(SUFFIXES)}
    return data[:, 0], probes, read_run_json(d, PROG)


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="output folder of a run (with probes/points.csv)")
    ap.add_argument("-o", "--output", required=True, metavar="PNG", help="figure to write")
    ap.add_argument("--probes", metavar="S1,S2", help="comma-separated probe names to plot (default: every probe of any run)")
    ap.add_argument("--field", choices=sorted(FIELDS), default="p", help="what to plot (default p)")
    ap.add_argument("--labels", nargs="+", metavar="LABEL", help="one legend label per run (default from run.json)")
    ap.add_argument("--tmax", type=float, default=None, help="end of the time axis [s]")
    ap.add_argument("--cols", type=int, default=None, help="panels per row (default: up to 2)")
    ap.add_argument("--title", default=None)
    args = ap.parse_args()
    if args.labels is not None and len(args.labels) != len(args.runs):
        ap.error(f"--labels: {len(args.labels)} labels for {len(args.runs)} runs")
    if args.cols is not None and args.cols < 1:
        ap.error("--cols must be >= 1")

    runs = []
    for i, r in enumerate(args.runs):
        t, probes, info = load_run(r)
        runs.append((args.labels[i] if args.labels else run_label(r, info), t, probes))

    names = []
    for _, _, probes in runs:
        names += [n for n in probes if n not in names]
    if args.probes:
        wanted = [n.strip() for n in args.probes.split(",") if n.strip()]
        if not wanted:
            ap.error("--probes: give at least one name")
        missing = [n for n in wanted if n not in names]
        if missing:
            fail(f"--probes: no run has a probe named {', '.join(missing)} (have {', '.join(names)})")
        names = wanted

    what, unit = FIELDS[args.field]
    n = len(names)
    cols = args.cols or min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.6 * rows), squeeze=False, sharex=True,
                             constrained_layout=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, name in zip(axes.flat, names):
        for k, (label, t, probes) in enumerate(runs):
            if name not in probes:
                continue
            if args.field not in probes[name]:
                fail(f"--field {args.field}: run '{label}' has no {name}_{args.field} (vz is 3D only)")
            y = np.where(probes[name]["n"] > 0, probes[name][args.field], np.nan)
            ax.plot(t, y, lw=1.2, color=colours[k % len(colours)], label=label)
        ax.set_title(name, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        ax.set_xlim(left=0, right=args.tmax)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    # The bottom panel of every column gets the time axis label and ticks.
    for ax in axes.flat[max(0, n - cols):n]:
        ax.set_xlabel("t [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    handles = [matplotlib.lines.Line2D([], [], lw=1.2, color=colours[k % len(colours)], label=label)
               for k, (label, _, _) in enumerate(runs)]
    axes.flat[0].legend(handles=handles, fontsize=8, loc="best")
    fig.suptitle(args.title or f"Point probes: {what}")
    try:
        fig.savefig(args.output, dpi=130)
    except OSError as e:
        fail(f"{args.output}: cannot write: {e}")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
