#!/usr/bin/python3
"""Map of the kernel gradient error (paper eq. 11, Fig. 1) from kernel_error.csv.

Two panels, left h(x) = h0, right h(x) = alpha*h0: log10 E over (eps, alpha),
the region E < threshold shaded, its contour, the points (0.5, 0.5) and
(0.55, 0.7) and, if given, the selected point. Written by `splitsph kernel-error`;
run by hand as

    /usr/bin/python3 tools/plot_kernel_error.py out/kernel_error/kernel_error.csv out.png \
        [--h-over-dx 1.0] [--threshold 0.009] [--selected EPS ALPHA]
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLUMNS = ("epsilon", "alpha", "error_h0", "error_alpha_h0")


def load(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.dtype.names is None or tuple(data.dtype.names) != COLUMNS:
        sys.exit(f"plot_kernel_error: {path}: expected columns {','.join(COLUMNS)}, got {data.dtype.names}")
    eps = np.unique(data["epsilon"])
    alpha = np.unique(data["alpha"])
    if eps.size * alpha.size != data.size:
        sys.exit(f"plot_kernel_error: {path}: not a full grid ({eps.size} x {alpha.size} != {data.size})")
    order = np.lexsort((data["alpha"], data["epsilon"]))  # eps-major, as written
    shape = (eps.size, alpha.size)
    return eps, alpha, {c: data[c][order].reshape(shape).T for c in COLUMNS[2:]}  # [alpha, eps]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--h-over-dx", type=float, default=None)
    ap.add_argument("--threshold", type=float, default=0.009)
    ap.add_argument("--selected", type=float, nargs=2, metavar=("EPS", "ALPHA"), default=None)
    ap.add_argument("--dimension", type=int, choices=(2, 3), default=2,
                    help="3: the cube pattern (E in d_ref^-5; the threshold is then a level, not the paper's)")
    args = ap.parse_args()

    eps, alpha, err = load(args.csv)
    both = (err["error_h0"] < args.threshold) & (err["error_alpha_h0"] < args.threshold)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True, constrained_layout=True)
    titles = {"error_h0": r"$h(\mathbf{x}) = h_0$", "error_alpha_h0": r"$h(\mathbf{x}) = \alpha h_0$"}
    # Colour range: 3 decades below to 2 above the threshold (E reaches ~1e5
    # at alpha -> 0 in the right panel, which would flatten everything else).
    vmin, vmax = np.log10(args.threshold) - 3.0, np.log10(args.threshold) + 2.0
    for ax, (col, e) in zip(axes, err.items()):
        le = np.log10(np.maximum(e, 1e-300))
        mesh = ax.pcolormesh(eps, alpha, le, shading="nearest", cmap="viridis", vmin=vmin, vmax=vmax)
        mesh.cmap.set_over("khaki")
        below = np.where(e < args.threshold, 1.0, np.nan)
        ax.pcolormesh(eps, alpha, below, shading="nearest", cmap="Greys", vmin=0, vmax=1.6, alpha=0.55)
        ax.contour(eps, alpha, e, levels=[args.threshold], colors="white", linewidths=1.5)
        ax.contour(eps, alpha, both.astype(float), levels=[0.5], colors="orange", linewidths=1.0,
                   linestyles="--")
        if args.selected is not None:
            ax.plot([args.selected[0]], [args.selected[1]], "s", mfc="none", mec="yellow", mew=2, ms=13,
                    label=f"selected ({args.selected[0]:.3g}, {args.selected[1]:.3g})", zorder=3)
        ax.plot([0.5], [0.5], "o", mfc="none", mec="black", ms=8, label="(0.5, 0.5)", zorder=4)
        ax.plot([0.55], [0.7], "o", color="red", ms=6, label="(0.55, 0.7) paper", zorder=4)
        ax.set_title(f"{titles[col]}: E < {args.threshold:g} shaded (white contour)")
        ax.set_xlabel(r"separation $\varepsilon$")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
    axes[0].set_ylabel(r"smoothing ratio $\alpha$")
    axes[1].legend(loc="lower right", fontsize=8)
    unit = r"$d_{ref}^{-5}$" if args.dimension == 3 else r"$d_{ref}^{-4}$"
    fig.colorbar(mesh, ax=axes, extend="both", label=r"$\log_{10} E$  [" + unit + "]", shrink=0.9)
    sup = "Kernel gradient error, eq. 11 (orange dashed: below threshold in both cases)"
    if args.dimension == 3:
        sup = ("Kernel gradient error, 3D cube pattern (orange dashed: below the selected point's level "
               "in both cases)")
    if args.h_over_dx is not None:
        sup += f", $h_0/d_{{ref}}$ = {args.h_over_dx:g}"
    fig.suptitle(sup)
    fig.savefig(args.png, dpi=130)


if __name__ == "__main__":
    main()
