#!/usr/bin/python3
"""The dam break that hits the opposite wall (cases/dambreak_impact.yaml)
against the experiments in data/: wall pressure and water heights.

    /usr/bin/python3 tools/plot_impact.py RUN_DIR... -o PNG [--labels A B ...]

Everything is non-dimensional with the run's H (its `length_scale`):
t* = t sqrt(g/H), p* = p/(rho0 g H), h/H. Compared:
- P1 (wall, y = 0.01 H) with Lobovsky et al. (2014) sensor 1 (H = 0.3 m),
- P4 (wall, y = 0.267 H) with Buchner (2002) P1 (H = 0.6 m, y = 0.26 H),
- B2 (wall, y = 0.973 H) with Buchner's P2,
- the water heights at x = 2.883 H and 4.542 H with Lobovsky's H2 and H4.
Prints, per run and for the experiments, the table of docs/validation/dambreak_impact.md ("Hard
cases" section: the arrival time of the front at the wall (first t* with
p* > 0.1 at P1), the peak p* at P1, the mean p* at P4 over t* in [3.5, 5]
(the quasi-static run-up), the second peak at P4 (max over t* in [5.3, 7]),
and h/H at H2 and H4 at t* = 1.6, 3 and 4.5.
"""
import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import runinfo  # noqa: E402

PROG = "plot_impact"
DATA = Path(__file__).resolve().parent.parent / "data"
TIMES_H = [1.6, 3.0, 4.5]


def fail(msg):
    sys.exit(f"{PROG}: error: {msg}")


def read_csv(path):
    """A CSV with '#' comment lines, a header row and numbers, as a numpy record array."""
    try:
        lines = [ln for ln in Path(path).read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    except OSError as e:
        fail(f"{path}: {e}")
    names = [n.strip() for n in lines[0].split(",")]
    rows = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]], dtype=float).reshape(-1, len(names))
    return np.rec.fromarrays(rows.T, names=[n.replace("=", "").replace(".", "") for n in names])


def experiments():
    e = {}
    e["P1"] = read_csv(DATA / "lobovsky2014_pressure_sensor1.csv")
    e["P4"] = read_csv(DATA / "buchner2002_pressure_P1.csv")
    e["B2"] = read_csv(DATA / "buchner2002_pressure_P2.csv")
    e["H2"] = read_csv(DATA / "lobovsky2014_water_level_H2.csv")
    e["H4"] = read_csv(DATA / "lobovsky2014_water_level_H4.csv")
    return e


def load_run(d):
    d = runinfo.run_dir(d, fail)
    info = runinfo.read_run_json(d, PROG) or {}
    par = info.get("parameters") or {}
    H = float(par.get("length_scale", 1.0))
    rho0 = float((par.get("fluid") or {}).get("density", 1000.0))
    g = math.hypot(*[float(x) for x in par.get("gravity", [0, -9.81])])
    pts = d / "probes" / "points.csv"
    wh = d / "probes" / "water_height.csv"
    if not pts.is_file() or not wh.is_file():
        fail(f"{d}: needs probes/points.csv and probes/water_height.csv (run cases/dambreak_impact.yaml)")
    p = read_csv(pts)
    w = read_csv(wh)
    s = math.sqrt(g / H)
    run = {"label": runinfo.run_label(d, info), "t": p["time"] * s, "tw": w["time"] * s}
    for name in ("P1", "P4", "B2"):
        if name + "_p" not in p.dtype.names:
            fail(f"{pts}: no probe {name} (run cases/dambreak_impact.yaml)")
        run[name] = p[name + "_p"] / (rho0 * g * H)
    cols = w.dtype.names[1:]
    if len(cols) < 4:
        fail(f"{wh}: expected the case's four water-height probes")
    run["H2"] = w[cols[1]] / H
    run["H4"] = w[cols[3]] / H
    return run


def summary(t, p1, t4, p4, th, h2, h4):
    """The table's figures from series (any of them may be None)."""
    out = {}
    if p1 is not None:
        k = np.argmax(p1 > 0.1) if np.any(p1 > 0.1) else None
        out["arrival"] = t[k] if k is not None else float("nan")
        out["peak"] = float(np.max(p1))
    if p4 is not None:
        m = (t4 >= 3.5) & (t4 <= 5.0)
        out["plateau"] = float(np.mean(p4[m])) if np.any(m) else float("nan")
        m = (t4 >= 5.3) & (t4 <= 7.0)
        out["second"] = float(np.max(p4[m])) if np.any(m) else float("nan")
    for name, h in (("H2", h2), ("H4", h4)):
        if h is not None:
            out[name] = [float(np.interp(ts, th, h)) for ts in TIMES_H]
    return out


def fmt(x):
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--labels", nargs="*")
    a = ap.parse_args()
    e = experiments()
    runs = [load_run(r) for r in a.runs]
    if a.labels:
        for r, lab in zip(runs, a.labels):
            r["label"] = lab
    fig, ax = plt.subplots(3, 2, figsize=(12, 11))
    panels = [
        (ax[0, 0], "P1", "wall pressure at y = 0.01 H", "Lobovsky et al. 2014, sensor 1 (H = 0.3 m)", "p_star"),
        (ax[0, 1], "P4", "wall pressure at y = 0.267 H", "Buchner 2002, P1 (H = 0.6 m)", "p_star"),
        (ax[1, 0], "B2", "wall pressure at y = 0.973 H", "Buchner 2002, P2", "p_star"),
        (ax[1, 1], "H2", "water height at x = 2.883 H", "Lobovsky et al. 2014, H2", "h_over_H"),
        (ax[2, 0], "H4", "water height at x = 4.542 H", "Lobovsky et al. 2014, H4", "h_over_H"),
    ]
    for axis, key, title, src, col in panels:
        axis.plot(e[key]["t_star"], e[key][col], "k.", ms=3, label=src)
        for r in runs:
            axis.plot(r["tw"] if key.startswith("H") else r["t"], r[key], lw=1, label=r["label"])
        axis.set_title(title)
        axis.set_xlabel("t sqrt(g/H)")
        axis.set_ylabel("h/H" if key.startswith("H") else "p/(rho g H)")
        axis.set_xlim(0, 8)
        axis.legend(fontsize=7)
    ax[2, 1].axis("off")
    fig.tight_layout()
    fig.savefig(a.output, dpi=110)

    rows = []
    ex = summary(e["P1"]["t_star"], e["P1"]["p_star"], e["P4"]["t_star"], e["P4"]["p_star"], None, None, None)
    ex.update(summary(None, None, None, None, e["H2"]["t_star"], e["H2"]["h_over_H"], None))
    ex.update(summary(None, None, None, None, e["H4"]["t_star"], None, e["H4"]["h_over_H"]))
    rows.append(("experiment (Lobovsky P1, H2, H4; Buchner P1 for P4)", ex))
    for r in runs:
        rows.append((r["label"], summary(r["t"], r["P1"], r["t"], r["P4"], r["tw"], r["H2"], r["H4"])))
    hdr = ["arrival t* (P1 > 0.1)", "peak p* P1", "mean p* P4, t* 3.5-5", "2nd peak p* P4, t* 5.3-7"]
    hdr += [f"h/H at H2, t* {ts:g}" for ts in TIMES_H] + [f"h/H at H4, t* {ts:g}" for ts in TIMES_H]
    print("| run | " + " | ".join(hdr) + " |")
    print("|---" * (len(hdr) + 1) + "|")
    for lab, s in rows:
        vals = [s.get("arrival"), s.get("peak"), s.get("plateau"), s.get("second")]
        vals += s.get("H2", [None] * 3) + s.get("H4", [None] * 3)
        print(f"| {lab} | " + " | ".join(fmt(v) for v in vals) + " |")
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
