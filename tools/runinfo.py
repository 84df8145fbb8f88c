"""What the splitsph tools share: a run folder's run.json and label, and
opening an HDF5 file with a clear error. Imported by plot_surge.py,
plot_water_height.py, plot_particles.py, compare_snapshots.py (and through
them tools/paper_report)."""
import json
import sys
from pathlib import Path


def run_dir(path, fail):
    """The run folder as a Path, or fail() with what was expected."""
    d = Path(path)
    if not d.is_dir():
        fail(f"{d}: not a folder (give the run's output folder, the one with run.json)")
    return d


def read_run_json(d, prog):
    """run.json of run folder d as a dict, or None (missing or invalid: a warning)."""
    rj = Path(d) / "run.json"
    if not rj.is_file():
        return None
    try:
        return json.loads(rj.read_text())
    except json.JSONDecodeError as e:
        print(f"{prog}: warning: {rj}: not valid JSON ({e}); labelling by folder name", file=sys.stderr)
        return None


def run_label(d, info):
    """'case, N particles' (or 'N0 → N' when split), with the refinement mode and (ε, α)."""
    if not info:
        return Path(d).name
    final = info.get("final_particles", "?")
    split = info.get("particles_split") or 0
    merged = info.get("particles_merged") or 0
    # A split adds 2^D - 1 particles, a merge removes as many.
    k = 2 ** int((info.get("parameters") or {}).get("dimension", 2)) - 1
    count = f"{final - k * (split - merged)} → {final}" if split and isinstance(final, int) else f"{final}"
    label = f"{info.get('case', Path(d).name)}, {count} particles"
    ref = (info.get("parameters") or {}).get("refinement") or {}
    if ref.get("mode", "none") != "none":
        label += f", {ref['mode']} (ε {ref.get('epsilon', '?'):.3g}, α {ref.get('alpha', '?'):.3g})"
    return label


def open_hdf5(path, fail):
    """An open h5py.File (read-only), or fail() naming the file and the problem."""
    try:
        import h5py
    except ImportError:
        fail("h5py is missing: run with /usr/bin/python3 (Debian's python3-h5py)")
    p = Path(path)
    if not p.is_file():
        fail(f"{p}: no such file")
    try:
        return h5py.File(p, "r")
    except OSError as e:
        fail(f"{p}: not a readable HDF5 file ({e})")
