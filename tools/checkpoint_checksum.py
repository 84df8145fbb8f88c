#!/usr/bin/env python3
"""Verify a splitsph checkpoint's checksums without running splitsph, or
write them anew after a deliberate edit.

    checkpoint_checksum.py verify CHECKPOINT.h5 [...]   # exit 0: all sound, 1: a mismatch
    checkpoint_checksum.py seal CHECKPOINT.h5           # rewrite every checksum from the contents

The checksums (format_version 5 on) are those io/checksum.hpp defines: each
/particles/<field> dataset's attribute `checksum`, the sum modulo 2^64 over
the particles of a hash of (the dataset's name, the particle's id, its row),
and the root attribute `attribute_checksums`, one line "NAME 0xHASH" per other
root attribute, sorted by name, then "attribute_checksums 0xHASH" of the lines
before it. This is a second implementation of that definition (numpy), so it
also checks the C++ one (ctest checkpoint_damage). `seal` makes a changed file
pass the checksums again: a test uses it to hand-make a checkpoint whose
values are unphysical but whose checksums are right. Needs h5py and numpy
(/usr/bin/python3 on Debian).
"""
import sys

import h5py
import numpy as np

U64 = np.uint64
SHIFT = U64(33)
K1, K2 = U64(0xFF51AFD7ED558CCD), U64(0xC4CEB9FE1A85EC53)
ID_SALT = U64(0x9E3779B97F4A7C15)
MASK = (1 << 64) - 1


def mix(x):
    """MurmurHash3's fmix64, on uint64 scalars or arrays (wrapping)."""
    x = np.asarray(x, dtype=U64)
    with np.errstate(over="ignore"):
        x = x ^ (x >> SHIFT)
        x = x * K1
        x = x ^ (x >> SHIFT)
        x = x * K2
        x = x ^ (x >> SHIFT)
    return x


def name_seed(name):
    h = 0xCBF29CE484222325
    for b in name.encode():
        h = ((h ^ b) * 0x100000001B3) & MASK
    return U64(h)


def words(data):
    """A dataset's values as 64-bit words, shape (N, components)."""
    a = np.asarray(data)
    if a.ndim == 1:
        a = a[:, None]
    if a.dtype == np.float64:
        return a.view(U64)
    return a.astype(U64)


def dataset_checksum(name, data, ids):
    h = name_seed(name) ^ mix(np.asarray(ids, dtype=U64) ^ ID_SALT)
    w = words(data)
    for c in range(w.shape[1]):
        h = mix(h ^ w[:, c])
    return int(np.sum(h, dtype=U64))  # wraps modulo 2^64


def attribute_hash(name, value):
    seed = name_seed(name)
    if isinstance(value, (bytes, np.bytes_, str)):
        b = value.encode() if isinstance(value, str) else bytes(value)
        h = mix(mix(seed ^ U64(4)) ^ U64(len(b)))
        for at in range(0, len(b), 8):
            h = mix(h ^ U64(int.from_bytes(b[at:at + 8], "little")))
        return int(h)
    v = np.asarray(value)
    if v.dtype.kind == "i":
        tag, word = 1, int(v) & MASK
    elif v.dtype.kind == "u":
        tag, word = 2, int(v)
    elif v.dtype == np.float64:
        tag, word = 3, int(v.view(U64))
    else:
        raise ValueError(f"attribute {name}: type {v.dtype} is not one a checkpoint holds")
    return int(mix(mix(seed ^ U64(tag)) ^ U64(word)))


def attribute_lines(f):
    body = "".join(f"{name} 0x{attribute_hash(name, f.attrs[name]):016x}\n"
                   for name in sorted(f.attrs) if name != "attribute_checksums")
    return body + f"attribute_checksums 0x{attribute_hash('attribute_checksums', body):016x}\n"


def verify(path):
    """The problems found, empty when every checksum matches."""
    problems = []
    with h5py.File(path, "r") as f:
        if "attribute_checksums" not in f.attrs:
            return [f"{path}: no attribute_checksums (format_version {f.attrs.get('format_version')}: "
                    "written before checkpoints carried checksums)"]
        stored = f.attrs["attribute_checksums"]
        stored = stored.decode() if isinstance(stored, (bytes, np.bytes_)) else str(stored)
        want = attribute_lines(f)
        if stored != want:
            a, b = stored.splitlines(), want.splitlines()
            names = sorted({line.split()[0] for line in set(a) ^ set(b)} - {"attribute_checksums"})
            names = names or ["attribute_checksums"]
            problems.append(f"{path}: root attributes differ from attribute_checksums: {', '.join(names)}")
        g = f["particles"]
        ids = g["id"][...]
        for name, d in g.items():
            if "checksum" not in d.attrs:
                problems.append(f"{path}: /particles/{name} has no checksum")
                continue
            got = dataset_checksum(name, d[...], ids)
            if got != int(d.attrs["checksum"]):
                problems.append(f"{path}: /particles/{name} fails its checksum "
                                f"(stored 0x{int(d.attrs['checksum']):016x}, its data gives 0x{got:016x})")
    return problems


def seal(path):
    with h5py.File(path, "r+") as f:
        g = f["particles"]
        ids = g["id"][...]
        for name, d in g.items():
            d.attrs["checksum"] = U64(dataset_checksum(name, d[...], ids))
        if "attribute_checksums" in f.attrs:
            del f.attrs["attribute_checksums"]
        f.attrs["attribute_checksums"] = np.bytes_(attribute_lines(f))


def main(argv):
    if len(argv) < 3 or argv[1] not in ("verify", "seal"):
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    if argv[1] == "seal":
        for path in argv[2:]:
            seal(path)
        return 0
    bad = False
    for path in argv[2:]:
        problems = verify(path)
        for p in problems:
            print(p)
        if not problems:
            print(f"{path}: ok")
        bad = bad or bool(problems)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
