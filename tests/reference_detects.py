#!/usr/bin/python3
"""The reference check can fail: a run that passes tools/reference.py check,
copied and changed in one place at a time, must fail it on that quantity
(and on no quantity that the change does not touch):

  diagnostics.csv  kinetic_energy of every row x (1 + 3 tol);
  probes/FILE      its first compared column + 3 tol x scale at every row;
  final snapshot   the velocity of every particle x (1 + 3 tol), tol the
                   largest of the velocity statistics';
  run.json         particles_split (or final_particles) + its tolerance + 1;
and a run of another case is refused as not comparable (exit 2).

    tests/reference_detects.py RUN_DIR REFERENCE_DIR
"""
import csv
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
import reference  # noqa: E402

TOOL = Path(__file__).resolve().parent.parent / "tools" / "reference.py"


def check(run_dir, ref_dir):
    r = subprocess.run(["/usr/bin/python3", str(TOOL), "check", str(run_dir), str(ref_dir)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return r.returncode, r.stdout


def failing(run_dir, ref_dir):
    return {q for r, g, q, _ in reference.compare(run_dir, ref_dir).failures()}


def rel_tol(tol, quantity):
    t = tol.of(quantity)
    if t is None or "rel" not in t:
        sys.exit(f"FAIL: {quantity}: expected a relative tolerance in the reference, got {t}")
    return t["rel"]


def scale_csv_column(path, column, change):
    with open(path) as f:
        rows = list(csv.reader(f))
    k = rows[0].index(column)
    for row in rows[1:]:
        row[k] = repr(change(float(row[k])))
    with open(path, "w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    run_dir, ref_dir = Path(sys.argv[1]), Path(sys.argv[2])
    rc, out = check(run_dir, ref_dir)
    if rc != 0:
        sys.exit(f"FAIL: the unchanged run does not pass (exit {rc}):\n{out}")
    _, tol = reference.load_reference(ref_dir)
    bad = []
    with tempfile.TemporaryDirectory(prefix="reference_detects.") as tmp:
        def variant(label, change, expect):
            d = Path(tmp) / label
            shutil.copytree(run_dir, d)
            change(d)
            got = failing(d, ref_dir)
            rc, _ = check(d, ref_dir)
            ok = rc == 1 and expect(got)
            print(f"{'ok  ' if ok else 'FAIL'} {label}: exit {rc}, failing {sorted(got)[:6]}"
                  f"{' ...' if len(got) > 6 else ''}")
            if not ok:
                bad.append(label)

        t = rel_tol(tol, "diagnostics:kinetic_energy")
        variant("kinetic_energy", lambda d: scale_csv_column(d / "diagnostics.csv", "kinetic_energy",
                                                             lambda x: x * (1 + 3 * t)),
                lambda got: got == {"diagnostics:kinetic_energy"})

        probes = [p for p in reference.series_files(ref_dir) if p.startswith("probes/")]
        if probes:
            rel = probes[0]
            header, rows = reference.read_csv(ref_dir / rel)
            group = reference.group_of(rel)
            col = next(c for c in header if c != "time" and tol.of(f"{group}:{c}") is not None
                       and "rel" in tol.of(f"{group}:{c}") and any(r[header.index(c)] != 0 for r in rows))
            shift = 3 * rel_tol(tol, f"{group}:{col}") * max(abs(r[header.index(col)]) for r in rows)
            variant(f"{group}:{col}", lambda d: scale_csv_column(d / rel, col, lambda x: x + shift),
                    lambda got: got == {f"{group}:{col}"})

        fields = json.loads((ref_dir / "final_state.json").read_text())["state"]["fields"]
        tv = max(rel_tol(tol, f"state:{f}:{stat}") for f in fields if f.startswith("velocity_")
                 for stat in fields[f] if tol.of(f"state:{f}:{stat}") is not None)

        def faster(d):
            import h5py
            with h5py.File(reference.last_snapshot(d), "r+") as f:
                v = f["particles"]["velocity"]
                v[...] = v[()] * (1 + 3 * tv)
        variant("final velocity", faster,
                lambda got: got and all(q.startswith("state:velocity_") for q in got))

        def one_more(d):
            j = json.loads((d / "run.json").read_text())
            key = "particles_split" if j.get("particles_split") else "final_particles"
            t = tol.of(f"run:{key}")
            j[key] += int(t.get("abs", 0)) + 1 if t else 1
            (d / "run.json").write_text(json.dumps(j))
        variant("run.json counter", one_more, lambda got: len(got) == 1 and next(iter(got)).startswith("run:"))

        d = Path(tmp) / "other_case"
        shutil.copytree(run_dir, d)
        j = json.loads((d / "run.json").read_text())
        j["case"] = j["case"] + "_other"
        (d / "run.json").write_text(json.dumps(j))
        rc, _ = check(d, ref_dir)
        print(f"{'ok  ' if rc == 2 else 'FAIL'} another case: exit {rc} (want 2)")
        if rc != 2:
            bad.append("other case")
    if bad:
        sys.exit(f"FAIL: the check missed: {', '.join(bad)}")
    print("reference_detects: every change was caught")


if __name__ == "__main__":
    main()
