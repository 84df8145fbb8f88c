#!/usr/bin/python3
"""Stored reference results (tests/reference/): compare a run against them,
run their scenarios, regenerate them, measure how far round-off moves them.

    tools/reference.py check RUN_DIR REFERENCE_DIR
    tools/reference.py run    [--binary build/splitsph] [--out DIR] [--jobs N] [NAME ...]
    tools/reference.py update [--binary build/splitsph] [--jobs N] [NAME ...]
    tools/reference.py record RUN_DIR REFERENCE_DIR
    tools/reference.py spread [--binary build/splitsph] [--jobs N] [--seeds K] [NAME ...]

A reference is a folder tests/reference/NAME/ with
  reference.json     written by hand: the scenario ("case", a case file
                     relative to the source tree, run on one rank), what it
                     covers ("about") and the tolerances (below); kept by update;
  diagnostics.csv,   the run's diagnostics.csv and probe files, at most
  probes/*.csv       MAX_ROWS rows each (first and last kept);
  final_state.json   the run's counters (run.json) and the statistics of its
                     last snapshot: per field component the mean, min, max
                     and the 5/25/50/75/95% quantiles, and the particles per
                     refinement level.
tests/reference/README.md says how the tolerances were set.

check compares every quantity the reference holds: a series at the
reference's times (the run's rows interpolated linearly in time; a column of
whole numbers, a count, takes the run's row nearest in time), a statistic of
the final state, a counter of run.json. Quantities are named FILE:COLUMN
(diagnostics:kinetic_energy, points:P1_p, surge_front:Z), state:FIELD:STAT
(state:pressure:q95), count:WHAT (count:particles, count:level_1) and
run:KEY (run:steps, run:particles_split). Each takes the tolerance of the
first pattern of reference.json's "tolerances" that matches its name
(fnmatch, in file order):
  {"rel": x}   |run - reference| <= x * scale, scale = the largest |value| of
               that quantity in the reference (of the column over the stored
               rows; of the field's min and max for a statistic);
  {"abs": x}   |run - reference| <= x (counts);
  null         not compared (rank- or wall-clock-dependent columns).
A quantity that no pattern matches is an error (exit 2), so that a new
column is a decision, not a silent pass. The report gives each group's
largest |difference| / tolerance, so the margin is visible in a passing run.

run: runs each reference's scenario with BINARY (one rank, one thread) into
DIR/NAME and checks it: how a modified binary is held against every
reference outside ctest. update: the same runs, then rewrites each
reference's data files (reference.json is kept); it first prints how far the
new run is from the old reference. Regenerate only in the commit that
changes the physics on purpose, and say why in its message (see
tests/reference/README.md). spread: the round-off yardstick the tolerances
are set against: each scenario re-run with the last bit of its state
perturbed (after step 1, position, velocity and density of every particle
moved by one ulp, up or down at random; --seeds K draws) and with |g| one
ulp larger; prints, per group, the largest |difference| / tolerance.

Exit status: 0 within tolerance, 1 outside (check, run, spread: the failing
quantities are listed), 2 not comparable (a missing file or column, a run of
another case, a bad argument).
"""
import argparse
import concurrent.futures
import csv
import fnmatch
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import runinfo

PROG = "reference"
SOURCE = Path(__file__).resolve().parent.parent
REFERENCES = SOURCE / "tests" / "reference"
MAX_ROWS = 100
QUANTILES = (5, 25, 50, 75, 95)
FIELDS = ("position", "velocity", "density", "pressure", "mass", "smoothing_length")
RUN_COUNTERS = ("final_particles", "particles_split", "particles_merged", "wall_crossings", "particles_left")


class NotComparable(Exception):
    pass


def fail(msg):
    raise NotComparable(msg)


# ----------------------------------------------------------------- reading


def read_csv(path):
    """(header, rows as lists of floats) of a CSV file the code wrote."""
    with open(path) as f:
        r = csv.reader(f)
        try:
            header = next(r)
        except StopIteration:
            fail(f"{path}: empty")
        rows = [[float(x) for x in row] for row in r if row]
    return header, rows


def series_files(run_dir):
    """Relative paths of the series a run wrote: diagnostics.csv and probes/*.csv."""
    d = Path(run_dir)
    files = []
    if (d / "diagnostics.csv").is_file():
        files.append("diagnostics.csv")
    if (d / "probes").is_dir():
        files += sorted(f"probes/{p.name}" for p in (d / "probes").glob("*.csv"))
    return files


def group_of(rel):
    return Path(rel).stem


def last_snapshot(run_dir):
    snaps = sorted(Path(run_dir, "snapshots").glob("snapshot_[0-9]*.h5"))
    if not snaps:
        fail(f"{run_dir}: no snapshots/snapshot_*.h5 (the final state's statistics need one)")
    return snaps[-1]


def state_statistics(path):
    """Statistics of a snapshot: {"step", "time", "particles", "levels": {k: n}, "fields": {...}}."""
    f = runinfo.open_hdf5(path, fail)
    with f:
        p = f["particles"]
        out = {"snapshot": Path(path).name, "step": int(f.attrs["step"]), "time": float(f.attrs["time"]),
               "particles": int(p["id"].shape[0])}
        level = np.asarray(p["level"][()]) if "level" in p else np.zeros(out["particles"], dtype=int)
        levels, counts = np.unique(level, return_counts=True)
        out["levels"] = {str(int(k)): int(n) for k, n in zip(levels, counts)}
        fields = {}
        for name in FIELDS:
            if name not in p:
                continue
            a = np.asarray(p[name][()], dtype=np.float64)
            cols = [(name, a)] if a.ndim == 1 else [(f"{name}_{'xyz'[k]}", a[:, k]) for k in range(a.shape[1])]
            for label, v in cols:
                q = np.percentile(v, QUANTILES) if v.size else [math.nan] * len(QUANTILES)
                s = {"mean": float(v.mean()) if v.size else math.nan,
                     "min": float(v.min()) if v.size else math.nan,
                     "max": float(v.max()) if v.size else math.nan}
                s.update({f"q{k:02d}": float(x) for k, x in zip(QUANTILES, q)})
                fields[label] = s
        out["fields"] = fields
    return out


def run_identity(run_dir):
    info = runinfo.read_run_json(run_dir, PROG)
    if info is None:
        fail(f"{run_dir}: no readable run.json (give a finished run's output folder)")
    ident = {"case": info.get("case"), "steps": info.get("steps"), "ranks": info.get("ranks")}
    for k in RUN_COUNTERS:
        if k in info:
            ident[k] = info[k]
    return ident


# ------------------------------------------------------------- tolerances


class Tolerances:
    def __init__(self, spec, where):
        if not isinstance(spec, dict) or not spec:
            fail(f"{where}: 'tolerances' must be a non-empty object of pattern: tolerance")
        self.rules = []
        for pattern, t in spec.items():
            if t is not None and not (isinstance(t, dict) and len(t) == 1 and next(iter(t)) in ("rel", "abs")
                                      and isinstance(next(iter(t.values())), (int, float))):
                fail(f"{where}: tolerance of {pattern!r} must be {{\"rel\": x}}, {{\"abs\": x}} or null, not {t!r}")
            self.rules.append((pattern, t))
        self.where = where

    def of(self, quantity):
        for pattern, t in self.rules:
            if fnmatch.fnmatchcase(quantity, pattern):
                return t
        fail(f"{self.where}: no tolerance pattern matches {quantity!r} (add one to 'tolerances')")


def allowed(t, scale):
    return t["abs"] if "abs" in t else t["rel"] * scale


def ratio(diff, limit):
    if math.isnan(diff):
        return math.inf
    if limit == 0:
        return 0.0 if diff == 0 else math.inf
    return diff / limit


def difference(a, b):
    if math.isnan(a) and math.isnan(b):
        return 0.0
    return abs(a - b)


# ----------------------------------------------------------------- compare


class Comparison:
    """Every compared quantity's worst |difference| / tolerance, by group."""

    def __init__(self):
        self.items = []  # (ratio, group, quantity, detail)

    def add(self, group, quantity, r, detail):
        self.items.append((r, group, quantity, detail))

    def failures(self):
        return [i for i in self.items if not i[0] <= 1.0]

    def worst_by_group(self):
        worst = {}
        for r, g, q, _ in self.items:
            if g not in worst or not r <= worst[g][0]:
                worst[g] = (r, q)
        return worst


def compare_series(comp, tol, ref_dir, run_dir, rel):
    """Each column of a stored series against the run's, at the reference's times: the run's
    rows interpolated linearly in time (exact where the times agree, and a change of the time
    step does not misalign the rows); a column of whole numbers in the reference (a count) takes
    the run's row nearest in time."""
    ref_header, ref_rows = read_csv(Path(ref_dir) / rel)
    path = Path(run_dir) / rel
    if not path.is_file():
        fail(f"{path}: missing (the reference has {rel})")
    header, rows = read_csv(path)
    for h, where in ((ref_header, Path(ref_dir) / rel), (header, path)):
        if "time" not in h:
            fail(f"{where}: no column 'time'")
    missing = [c for c in ref_header if c not in header]
    if missing:
        fail(f"{path}: no column(s) {', '.join(missing)} (the reference has them)")
    group = group_of(rel)
    ref = np.array(ref_rows, dtype=np.float64).reshape(len(ref_rows), len(ref_header))
    run = np.array(rows, dtype=np.float64).reshape(len(rows), len(header))
    t_ref, t_run = ref[:, ref_header.index("time")], run[:, header.index("time")]
    if run.shape[0] == 0:
        fail(f"{path}: no rows")
    # Rows past the run's last time (a run that stopped early, or a time step that ends a
    # step-limited run sooner) compare with the run's last row, and then fail on the values.
    t_at = np.clip(t_ref, t_run[0], t_run[-1])
    for c in ref_header:
        if c == "time":
            continue
        q = f"{group}:{c}"
        t = tol.of(q)
        if t is None:
            continue
        want = ref[:, ref_header.index(c)]
        column = run[:, header.index(c)]
        if np.all(np.isnan(want) | (want == np.round(want))):
            # A count (particles, splits, a probe's _n): the run's row nearest in time, not a fraction.
            nearest = np.clip(np.searchsorted(t_run, t_at), 1, len(t_run) - 1) if len(t_run) > 1 else np.zeros(
                len(t_at), dtype=int)
            if len(t_run) > 1:
                nearest = np.where(np.abs(t_run[nearest - 1] - t_at) <= np.abs(t_run[nearest] - t_at), nearest - 1,
                                   nearest)
            got = column[nearest]
        else:
            got = np.interp(t_at, t_run, column)
        finite = np.abs(want[~np.isnan(want)])
        scale = float(finite.max()) if finite.size else 0.0
        limit = allowed(t, scale)
        worst = None
        for i in range(len(want)):
            d = difference(float(got[i]), float(want[i]))
            r = ratio(d, limit)
            if worst is None or not r <= worst[0]:
                worst = (r, i, d)
        if worst is not None:
            r, i, d = worst
            late = f" (the run ends at t = {t_run[-1]:.6g})" if t_ref[i] > t_run[-1] else ""
            comp.add(group, q, r, f"t = {t_ref[i]:.6g}{late}: run {got[i]:.9g}, reference {want[i]:.9g}, "
                                  f"|diff| {d:.3g}, tolerance {limit:.3g} ({_tol_text(t, scale)})")


def _tol_text(t, scale):
    return f"abs {t['abs']:g}" if "abs" in t else f"rel {t['rel']:g} of {scale:.4g}"


def compare_state(comp, tol, ref_state, state):
    t = tol.of("state:time")
    if t is not None:
        limit = allowed(t, abs(ref_state["time"]))
        d = abs(state["time"] - ref_state["time"])
        comp.add("state", "state:time", ratio(d, limit),
                 f"final snapshot {state['snapshot']} at t = {state['time']:.9g}, the reference's "
                 f"{ref_state['snapshot']} at t = {ref_state['time']:.9g}, tolerance {limit:.3g}")
    for name, got, want in [("count:particles", state["particles"], ref_state["particles"])] + [
            (f"count:level_{k}", state["levels"].get(k, 0), ref_state["levels"].get(k, 0))
            for k in sorted(set(state["levels"]) | set(ref_state["levels"]), key=int)]:
        t = tol.of(name)
        if t is not None:
            limit = allowed(t, abs(want))
            comp.add("state", name, ratio(abs(got - want), limit),
                     f"run {got}, reference {want}, tolerance {limit:g} ({_tol_text(t, abs(want))})")
    for field, stats in ref_state["fields"].items():
        if field not in state["fields"]:
            fail(f"final snapshot: no field {field} (the reference has it)")
        scale = max(abs(stats["min"]), abs(stats["max"]))
        for stat, want in stats.items():
            q = f"state:{field}:{stat}"
            t = tol.of(q)
            if t is None:
                continue
            got = state["fields"][field][stat]
            limit = allowed(t, scale)
            d = difference(got, want)
            comp.add("state", q, ratio(d, limit),
                     f"run {got:.9g}, reference {want:.9g}, |diff| {d:.3g}, tolerance {limit:.3g} "
                     f"({_tol_text(t, scale)})")


def compare_run(comp, tol, ref_run, run):
    for k, want in ref_run.items():
        if k in ("case", "ranks"):
            continue
        q = f"run:{k}"
        t = tol.of(q)
        if t is None:
            continue
        got = run.get(k)
        if got is None:
            fail(f"run.json has no {k!r} (the reference has it)")
        limit = allowed(t, abs(want))
        comp.add("run", q, ratio(abs(got - want), limit),
                 f"run {got}, reference {want}, tolerance {limit:g} ({_tol_text(t, abs(want))})")


def load_reference(ref_dir):
    ref_dir = Path(ref_dir)
    spec_path = ref_dir / "reference.json"
    if not spec_path.is_file():
        fail(f"{ref_dir}: no reference.json (not a reference folder)")
    try:
        spec = json.loads(spec_path.read_text())
    except json.JSONDecodeError as e:
        fail(f"{spec_path}: not valid JSON ({e})")
    for k in ("case", "tolerances"):
        if k not in spec:
            fail(f"{spec_path}: no {k!r}")
    return spec, Tolerances(spec["tolerances"], spec_path)


def compare(run_dir, ref_dir):
    """The Comparison of a run with a stored reference (NotComparable when it cannot be made)."""
    ref_dir = Path(ref_dir)
    spec, tol = load_reference(ref_dir)
    final_path = ref_dir / "final_state.json"
    if not final_path.is_file():
        fail(f"{ref_dir}: no final_state.json (regenerate: tools/reference.py update {ref_dir.name})")
    ref_final = json.loads(final_path.read_text())
    run = run_identity(run_dir)
    if run["case"] != ref_final["run"]["case"]:
        fail(f"{run_dir}: a run of case {run['case']!r}, the reference is of {ref_final['run']['case']!r}")
    comp = Comparison()
    for rel in series_files(ref_dir):
        compare_series(comp, tol, ref_dir, run_dir, rel)
    state = state_statistics(last_snapshot(run_dir))
    if state["step"] != run["steps"]:
        fail(f"{run_dir}: the last snapshot, {state['snapshot']}, is of step {state['step']}, the run ended at "
             f"step {run['steps']} (a folder with an older run's snapshots?)")
    compare_state(comp, tol, ref_final["state"], state)
    compare_run(comp, tol, ref_final["run"], run)
    return comp


def report(comp, label, show=25):
    fails = comp.failures()
    worst = comp.worst_by_group()
    print(f"{label}: {len(comp.items)} quantities, {len(fails)} outside tolerance")
    for g, (r, q) in sorted(worst.items()):
        print(f"  {g:<14} largest |diff| / tolerance {r:.3g}  ({q})")
    # The relative ones first, largest first (by how much), then the counts that differ.
    rel = sorted((i for i in fails if math.isfinite(i[0])), key=lambda i: -i[0])
    counts = [i for i in fails if not math.isfinite(i[0])]
    shown = rel[:show] + counts[:max(show - len(rel[:show]), 5)]
    for r, g, q, detail in shown:
        print(f"  FAIL {q}: {r:.3g} x tolerance; {detail}")
    if len(fails) > len(shown):
        print(f"  ... and {len(fails) - len(shown)} more")
    return not fails


# ------------------------------------------------------------------ record


def subsample(n, limit=MAX_ROWS):
    if n <= limit:
        return list(range(n))
    return sorted(set(int(round(x)) for x in np.linspace(0, n - 1, limit)))


def record(run_dir, ref_dir):
    """Writes the data files of reference ref_dir from the run in run_dir."""
    run_dir, ref_dir = Path(run_dir), Path(ref_dir)
    ident = run_identity(run_dir)
    state = state_statistics(last_snapshot(run_dir))
    for old in series_files(ref_dir):
        (ref_dir / old).unlink()
    for rel in series_files(run_dir):
        src = run_dir / rel
        with open(src) as f:
            lines = f.read().splitlines()
        header, body = lines[0], [l for l in lines[1:] if l]
        dst = ref_dir / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        keep = subsample(len(body))
        with open(dst, "w") as f:
            f.write(header + "\n")
            f.writelines(body[i] + "\n" for i in keep)
    final = {"run": ident, "state": state}
    (ref_dir / "final_state.json").write_text(json.dumps(final, indent=1) + "\n")


# ------------------------------------------------------------------- runs


def reference_names(names):
    have = sorted(p.parent.name for p in REFERENCES.glob("*/reference.json"))
    if not names:
        return have
    unknown = [n for n in names if n not in have]
    if unknown:
        fail(f"no reference {', '.join(unknown)} in {REFERENCES} (have: {', '.join(have)})")
    return names


def run_case(binary, name, out, extra=(), restart=None):
    spec, _ = load_reference(REFERENCES / name)
    cmd = [str(binary), "run", str(SOURCE / spec["case"]), "--quiet", "--threads", "1", "--out", str(out), *extra]
    if restart:
        cmd += ["--restart", str(restart)]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        fail(f"{name}: {' '.join(cmd)} exited {r.returncode}:\n{r.stdout[-2000:]}")


def parallel(jobs, fn, items):
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as ex:
        futures = {ex.submit(fn, i): i for i in items}
        results = {}
        for fu in concurrent.futures.as_completed(futures):
            try:
                results[futures[fu]] = fu.result()
            except NotComparable as e:
                results[futures[fu]] = e
    return [results[i] for i in items]


def cmd_run(a):
    names = reference_names(a.names)
    out = Path(a.out)
    for n in names:
        shutil.rmtree(out / n, ignore_errors=True)
    errs = parallel(a.jobs, lambda n: run_case(a.binary, n, out / n), names)
    ok, bad = True, False
    for n, e in zip(names, errs):
        if isinstance(e, NotComparable):
            print(f"{n}: {e}", file=sys.stderr)
            bad = True
            continue
        ok = report(compare(out / n, REFERENCES / n), n) and ok
    return 2 if bad else (0 if ok else 1)


def cmd_update(a):
    names = reference_names(a.names)
    with tempfile.TemporaryDirectory(prefix="reference_update.") as tmp:
        errs = parallel(a.jobs, lambda n: run_case(a.binary, n, Path(tmp) / n), names)
        for n, e in zip(names, errs):
            if isinstance(e, NotComparable):
                raise e
        for n in names:
            ref = REFERENCES / n
            if (ref / "final_state.json").is_file():
                try:
                    report(compare(Path(tmp) / n, ref), f"{n} (the new run against the old reference)", show=10)
                except NotComparable as e:
                    print(f"{n}: the old reference is not comparable: {e}")
            record(Path(tmp) / n, ref)
            size = sum(p.stat().st_size for p in ref.rglob("*") if p.is_file())
            print(f"{n}: recorded in {ref} ({size / 1024:.0f} KB)")
    return 0


def perturb_state(path, seed):
    """Moves position, velocity and density of every particle of checkpoint path by one ulp, up or down."""
    import h5py

    rng = np.random.default_rng(seed)
    with h5py.File(path, "r+") as f:
        for name in ("position", "velocity", "density"):
            ds = f["particles"][name]
            a = ds[()]
            up = rng.random(a.shape) < 0.5
            ds[...] = np.where(up, np.nextafter(a, np.inf), np.nextafter(a, -np.inf))


def spread_one(binary, name, kind, out):
    """One perturbed run of reference name into out; kind: ('state', seed) | ('restart',) | ('gravity',)."""
    if kind[0] == "gravity":
        probe = out.with_name(out.name + "_gravity_probe")
        run_case(binary, name, probe, ["--set", "time.max_steps=1"])
        g = json.loads((probe / "run.json").read_text())["parameters"]["gravity"]
        g = [float(np.nextafter(x, math.copysign(math.inf, x))) if x != 0 else 0.0 for x in g]
        run_case(binary, name, out, ["--set", "gravity=[" + ", ".join(repr(x) for x in g) + "]"])
        return
    # Step 1 with a checkpoint, (perturbed,) continued in the same folder.
    run_case(binary, name, out, ["--set", "time.max_steps=1", "--set", "output.checkpoint_at_end=true"])
    ckpts = sorted((out / "checkpoints").glob("checkpoint_*.h5"))
    if not ckpts:
        fail(f"{name}: the 1-step run wrote no checkpoint")
    if kind[0] == "state":
        perturb_state(ckpts[-1], kind[1])
    run_case(binary, name, out, restart=ckpts[-1])


def cmd_spread(a):
    names = reference_names(a.names)
    kinds = [("restart",), ("gravity",)] + [("state", s) for s in range(1, a.seeds + 1)]
    jobs = [(n, k) for n in names for k in kinds]
    with tempfile.TemporaryDirectory(prefix="reference_spread.") as tmp:
        def one(job):
            n, k = job
            out = Path(tmp) / n / "_".join(map(str, k))
            spread_one(a.binary, n, k, out)
            return compare(out, REFERENCES / n)

        results = parallel(a.jobs, one, jobs)
        status = 0
        for n in names:
            print(f"{n}:")
            worst = {}
            for (jn, k), c in zip(jobs, results):
                if jn != n:
                    continue
                label = " ".join(map(str, k))
                if isinstance(c, NotComparable):
                    print(f"  {label}: not comparable: {c}")
                    status = 2
                    continue
                for g, (r, q) in c.worst_by_group().items():
                    if g not in worst or not r <= worst[g][0]:
                        worst[g] = (r, q, label)
                if k[0] == "restart" and any(i[0] != 0 for i in c.items):
                    print("  restart (unperturbed): differs from the reference: the reference is stale")
                    status = max(status, 1)
                if c.failures():
                    status = max(status, 1)
            for g, (r, q, label) in sorted(worst.items()):
                print(f"  {g:<14} largest |diff| / tolerance {r:.3g}  ({q}, {label})")
    return status


def main():
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("check", help="compare RUN_DIR with REFERENCE_DIR")
    p.add_argument("run_dir")
    p.add_argument("ref_dir")
    p = sub.add_parser("record", help="write REFERENCE_DIR's data files from RUN_DIR")
    p.add_argument("run_dir")
    p.add_argument("ref_dir")
    for name, helptext in (("run", "run and check the references' scenarios"),
                           ("update", "regenerate the references' data files"),
                           ("spread", "round-off spread against the tolerances")):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("--binary", default=str(SOURCE / "build" / "splitsph"), help="default: build/splitsph")
        p.add_argument("--jobs", type=int, default=2, help="runs at once (default 2)")
        p.add_argument("names", nargs="*", metavar="NAME", help="references (default: all in tests/reference)")
        if name == "run":
            p.add_argument("--out", default="out/reference", help="default out/reference")
        if name == "spread":
            p.add_argument("--seeds", type=int, default=2, help="state perturbations per reference (default 2)")
    a = ap.parse_args()
    try:
        if a.cmd == "check":
            ok = report(compare(a.run_dir, a.ref_dir), Path(a.ref_dir).name)
            return 0 if ok else 1
        if a.cmd == "record":
            record(a.run_dir, a.ref_dir)
            return 0
        if not Path(a.binary).is_file():
            fail(f"--binary {a.binary}: no such file (build first, or give the binary)")
        return {"run": cmd_run, "update": cmd_update, "spread": cmd_spread}[a.cmd](a)
    except NotComparable as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
