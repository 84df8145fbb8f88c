#!/usr/bin/python3
"""Water height H(t) at the probe positions of one or more runs.

Reads each run's probes/water_height.csv (written when the case lists
output.probes.water_height: columns `time`, then one per probe position named
`H_at_x=<x>`, in 3D `H_at_x=<x>_y=<y>`) and draws one panel per probe
position with the runs overlaid,
so that runs at different resolutions compare directly (the paper's drop
splash, Fig. 5).

    /usr/bin/python3 tools/plot_water_height.py out/dropsplash /tmp/ds_fine -o height.png \\
        [--labels unrefined "fully refined"] [--probes 0 6.25] [--tmax 10]
    (3D: --probes 0,0 4,0: x,y pairs)

A run is labelled from its run.json ("<case>, <final_particles> particles";
"<initial> → <final>" and the refinement mode, epsilon and alpha when it split
particles) unless --labels.
"""
import argparse
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import runinfo  # noqa: E402
from runinfo import read_run_json, run_label  # noqa: E402

PROG = "plot_water_height"
PREFIX = "H_at_x="


def fail(msg):
    sys.exit(f"{PROG}: error: {msg}")


def load_run(run_dir):
    """(time, {x: H}, run.json or None) of one run folder."""
    d = runinfo.run_dir(run_dir, fail)
    path = d / "probes" / "water_height.csv"
    if not path.is_file():
        fail(f"{path}: missing (does the case list output.probes.water_height?)")
    with path.open(newline="") as f:
        header = next(csv.reader(f), None)
    if not header or header[0].strip() != "time" or len(header) < 2:
        fail(f"{path}: expected columns time,{PREFIX}<x>,..., got {header}")
    xs = []
    for col in header[1:]:
        col = col.strip()
        if not col.startswith(PREFIX):
            fail(f"{path}: column '{col}' is not named {PREFIX}<x>")
        try:
            xs.append(parse_position(col[len(PREFIX):].replace("_y=", ",")))
        except ValueError:
            fail(f"{path}: column '{col}': '{col[len(PREFIX):]}' is not a position (x, or x_y=y in 3D)")
    try:
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except ValueError as e:
        fail(f"{path}: cannot read: {e}")
    if data.shape[0] == 0:
        fail(f"{path}: no rows")
    if data.shape[1] != len(header):
        fail(f"{path}: {data.shape[1]} values per row, {len(header)} columns in the header")
    info = read_run_json(d, PROG)
    return data[:, 0], {x: data[:, k + 1] for k, x in enumerate(xs)}, info


def parse_position(text):
    """'x' (2D) or 'x,y' (3D) as a tuple of floats; ValueError otherwise."""
    v = tuple(float(c) for c in text.split(","))
    if len(v) not in (1, 2):
        raise ValueError(text)
    return v


def name(x):
    return f"x = {x[0]:g} m" if len(x) == 1 else f"(x, y) = ({x[0]:g}, {x[1]:g}) m"


def find(xs, x):
    for k in xs:
        if len(k) == len(x) and all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9) for a, b in zip(k, x)):
            return k
    return None


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", metavar="RUN_DIR", help="output folder of a run (with probes/water_height.csv)")
    ap.add_argument("-o", "--output", required=True, metavar="PNG", help="figure to write")
    ap.add_argument("--labels", nargs="+", metavar="LABEL", help="one legend label per run (default from run.json)")
    ap.add_argument("--probes", nargs="+", metavar="X[,Y]",
                    help="probe positions to plot [m]: x, in 3D x,y (default: every position of any run)")
    ap.add_argument("--tmax", type=float, default=None, help="end of the time axis [s]")
    ap.add_argument("--cols", type=int, default=None, help="panels per row (default: up to 2)")
    ap.add_argument("--title", default="Water height at the probes")
    args = ap.parse_args()
    if args.labels is not None and len(args.labels) != len(args.runs):
        ap.error(f"--labels: {len(args.labels)} labels for {len(args.runs)} runs")
    if args.cols is not None and args.cols < 1:
        ap.error("--cols must be >= 1")

    if args.probes:
        try:
            args.probes = [parse_position(p) for p in args.probes]
        except ValueError as e:
            ap.error(f"--probes: '{e}' is not x or x,y")
    runs = []
    for i, r in enumerate(args.runs):
        t, h, info = load_run(r)
        runs.append((args.labels[i] if args.labels else run_label(r, info), t, h))

    positions = []
    for _, _, h in runs:
        for x in h:
            if find(positions, x) is None:
                positions.append(x)
    if args.probes:
        missing = [x for x in args.probes if find(positions, x) is None]
        if missing:
            fail(f"--probes: no run has a probe at {'; '.join(name(x) for x in missing)} "
                 f"(have {'; '.join(name(x) for x in sorted(positions))})")
        positions = [find(positions, x) for x in args.probes]
    else:
        positions.sort()

    n = len(positions)
    cols = args.cols or min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.6 * rows), squeeze=False, sharex=True,
                             constrained_layout=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, x in zip(axes.flat, positions):
        for k, (label, t, h) in enumerate(runs):
            key = find(h, x)
            if key is not None:
                ax.plot(t, h[key], lw=1.5, color=colours[k % len(colours)], label=label)
        ax.set_title(name(x), fontsize=10)
        ax.set_ylabel("H [m]")
        ax.grid(alpha=0.3)
        if args.tmax is not None:
            ax.set_xlim(right=args.tmax)
        ax.set_xlim(left=0)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    # The last row's hidden panels: label the visible panels above them.
    for ax in axes.flat[max(0, n - cols):n]:
        ax.set_xlabel("t [s]")
        ax.xaxis.set_tick_params(labelbottom=True)
    handles = [matplotlib.lines.Line2D([], [], lw=1.5, color=colours[k % len(colours)], label=label)
               for k, (label, _, _) in enumerate(runs)]
    axes.flat[0].legend(handles=handles, fontsize=8, loc="best")
    fig.suptitle(args.title)
    try:
        fig.savefig(args.output, dpi=130)
    except OSError as e:
        fail(f"{args.output}: cannot write: {e}")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
