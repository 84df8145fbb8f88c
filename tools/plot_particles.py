#!/usr/bin/python3
"""Particle positions of one or more snapshots, coloured by a field.

One panel per snapshot (titled with its time and particle count), all panels
on the same axes range and the same colour scale. Each marker is a disc of
diameter --size * smoothing_length in data units (default 0.6: at h/dx = 1.3
an original particle is drawn 0.78 dx wide, and the daughters of a split with
(epsilon, alpha) = (0.55, 0.7), 0.55 dx apart, just touch). For the paper's particle figures
(Fig. 2 dam break, Fig. 4 drop splash).

    /usr/bin/python3 tools/plot_particles.py out/dambreak/snapshots/snapshot_00000{1,3}.h5 \\
        -o particles.png --color level [--xlim 0 150 --ylim 0 30] [--cols 2]

3D snapshots are projected onto a plane (--plane xz, the default, xy or yz),
the particles nearest to the viewer drawn last.

Colours: speed |v| [m/s], level (0 = original size, k = split k times),
pressure [Pa], density [kg/m^3]. Particles whose kind is not 0 (walls, ghosts;
only written when asked) are drawn grey.
"""
import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import runinfo  # noqa: E402

PROG = "plot_particles"
FIELDS = {
    "speed": r"speed $|\mathbf{v}|$ [m/s]",
    "level": "refinement level",
    "pressure": "pressure [Pa]",
    "density": r"density [kg/m$^3$]",
}


def fail(msg):
    sys.exit(f"{PROG}: error: {msg}")


def load(path, field, plane="xz"):
    p = Path(path)
    f = runinfo.open_hdf5(p, fail)

    with f:
        if "particles" not in f:
            fail(f"{p}: no /particles group (not a splitsph snapshot?)")
        g = f["particles"]
        need = ["position", "smoothing_length"] + {"speed": ["velocity"]}.get(field, [field])
        for name in need:
            if name not in g:
                fail(f"{p}: no dataset /particles/{name}")
        x = np.asarray(g["position"][...], dtype=float)
        if x.ndim != 2 or x.shape[1] not in (2, 3):
            fail(f"{p}: /particles/position has shape {x.shape}; expected N x 2 or N x 3")
        dim = x.shape[1]
        if dim == 3:
            # 3D: the projection onto the plane of `plane` (default x-z, the
            # vertical plane of the 3D cases), nearest to the viewer drawn last.
            a, b = "xyz".index(plane[0]), "xyz".index(plane[1])
            depth = 3 - a - b
            order = np.argsort(-x[:, depth], kind="stable")
        else:
            a, b, order = 0, 1, np.arange(len(x))
        h = np.asarray(g["smoothing_length"][...], dtype=float)
        if field == "speed":
            c = np.linalg.norm(np.asarray(g["velocity"][...], dtype=float), axis=1)
        else:
            c = np.asarray(g[field][...], dtype=float)
        kind = np.asarray(g["kind"][...]) if "kind" in g else np.zeros(len(x), dtype=np.uint8)
        # A snapshot's time and step, or a checkpoint's (simulated_time, steps).
        t_key = next((k for k in ("time", "simulated_time") if k in f.attrs), None)
        s_key = next((k for k in ("step", "steps") if k in f.attrs), None)
        time = float(f.attrs[t_key]) if t_key else float("nan")
        step = int(f.attrs[s_key]) if s_key else None
    if not (len(h) == len(c) == len(kind) == len(x)):
        fail(f"{p}: datasets of different lengths")
    x, h, c, kind = x[order][:, [a, b]], h[order], c[order], kind[order]
    return {"path": p, "x": x, "h": h, "c": c, "fluid": kind == 0, "time": time, "step": step, "dim": dim}


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snapshots", nargs="+", metavar="SNAPSHOT.h5")
    ap.add_argument("-o", "--output", required=True, metavar="PNG")
    ap.add_argument("--color", choices=sorted(FIELDS), default="speed", help="field that colours the particles")
    ap.add_argument("--cols", type=int, default=None, help="panels per row (default: up to 3)")
    ap.add_argument("--plane", choices=["xz", "xy", "yz"], default="xz",
                    help="3D snapshots: the plane they are projected onto (default xz)")
    ap.add_argument("--xlim", nargs=2, type=float, metavar=("MIN", "MAX"), help="default: all particles")
    ap.add_argument("--ylim", nargs=2, type=float, metavar=("MIN", "MAX"), help="default: all particles")
    ap.add_argument("--vmin", type=float, help="colour scale minimum (default: over all snapshots)")
    ap.add_argument("--vmax", type=float, help="colour scale maximum (default: over all snapshots)")
    ap.add_argument("--cmap", default=None, help="matplotlib colour map (default viridis; level: a discrete one)")
    ap.add_argument("--size", type=float, default=0.6,
                    help="marker diameter / smoothing length (default 0.6)")
    ap.add_argument("--panel-width", type=float, default=5.0, help="inches (default 5)")
    ap.add_argument("--title", default=None, help="figure title")
    args = ap.parse_args()
    if args.cols is not None and args.cols < 1:
        ap.error("--cols must be >= 1")
    if args.size <= 0:
        ap.error("--size must be > 0")

    snaps = [load(s, args.color, args.plane) for s in args.snapshots]

    allx = np.concatenate([s["x"] for s in snaps])
    allh = np.concatenate([s["h"] for s in snaps])
    if allx.size == 0:
        fail("the snapshots hold no particles")
    pad = allh.max() if allh.size else 0.0
    xlim = args.xlim or (allx[:, 0].min() - pad, allx[:, 0].max() + pad)
    ylim = args.ylim or (allx[:, 1].min() - pad, allx[:, 1].max() + pad)
    if not (xlim[1] > xlim[0] and ylim[1] > ylim[0]):
        fail(f"empty axes range x {xlim}, y {ylim}")

    fluid_c = np.concatenate([s["c"][s["fluid"]] for s in snaps])
    if args.color == "level":
        top = int(max(1, fluid_c.max() if fluid_c.size else 1, args.vmax or 0))
        bounds = np.arange(-0.5, top + 1.0)
        cmap = plt.get_cmap(args.cmap or "coolwarm", top + 1)
        norm = matplotlib.colors.BoundaryNorm(bounds, cmap.N)
    else:
        vmin = args.vmin if args.vmin is not None else (fluid_c.min() if fluid_c.size else 0.0)
        vmax = args.vmax if args.vmax is not None else (fluid_c.max() if fluid_c.size else 1.0)
        if vmax <= vmin:
            vmax = vmin + (abs(vmin) * 1e-6 or 1.0)
        cmap = plt.get_cmap(args.cmap or "viridis")
        norm = matplotlib.colors.Normalize(vmin, vmax)

    n = len(snaps)
    cols = args.cols or min(n, 3)
    rows = (n + cols - 1) // cols
    aspect = (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    pw = args.panel_width
    fig, axes = plt.subplots(rows, cols, figsize=(pw * cols + 1.2, pw * aspect * rows + 0.9 + 0.35 * rows),
                             squeeze=False, constrained_layout=True, dpi=130)
    scatters = []
    for ax, s in zip(axes.flat, snaps):
        f = s["fluid"]
        sc = ax.scatter(s["x"][f, 0], s["x"][f, 1], c=s["c"][f], cmap=cmap, norm=norm, s=1, linewidths=0)
        scatters.append((ax, sc, s["h"][f]))
        if (~f).any():
            sg = ax.scatter(s["x"][~f, 0], s["x"][~f, 1], c="0.6", s=1, linewidths=0)
            scatters.append((ax, sg, s["h"][~f]))
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        step = f", step {s['step']}" if s["step"] is not None else ""
        ax.set_title(f"t = {s['time']:.3f} s{step}, {int(f.sum())} particles", fontsize=9)
        ax.set_xlabel(f"{'x' if s['dim'] == 2 else args.plane[0]} [m]")
        ax.set_ylabel(f"{'y' if s['dim'] == 2 else args.plane[1]} [m]")
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    cb = fig.colorbar(scatters[0][1], ax=axes[:, -1].tolist() if cols > 1 else axes.ravel().tolist(),
                      label=FIELDS[args.color], shrink=0.9)
    if args.color == "level":
        cb.set_ticks(np.arange(0, top + 1))
    if args.title:
        fig.suptitle(args.title)

    # Marker sizes in points^2 from the data-to-display scale, once the layout is fixed.
    fig.canvas.draw()
    for ax, sc, h in scatters:
        (x0, _), (x1, _) = ax.transData.transform([(0.0, 0.0), (1.0, 0.0)])
        pts_per_m = abs(x1 - x0) * 72.0 / fig.dpi
        sc.set_sizes((args.size * h * pts_per_m) ** 2)
    fig.set_layout_engine("none")  # keep the axes where the sizes were computed
    try:
        fig.savefig(args.output, dpi=fig.dpi)
    except OSError as e:
        fail(f"{args.output}: cannot write: {e}")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
